"""Project files: inputs (relative paths with SHA-256), settings and edit records.

Replaying a project gives the exact same result; an input that changed
since the project was saved is reported, never silently used. Files of the
first schema (``rtedit-project/1``: decomposition, transfer and ``pure`` at
the top) are read too.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass, field, replace
from pathlib import Path

from rtedit.edit.operations import EditError
from rtedit.edit.postprocess import PostOptions
from rtedit.edit.settings import Decomposition, Preparation, Settings, SettingsError
from rtedit.edit.stack import EditStack
from rtedit.edit.transfer import TransferSpec
from rtedit.errors import RteditError

SCHEMA = "rtedit-project/2"
OLD_SCHEMA = "rtedit-project/1"


class ProjectError(RteditError):
    """A project file is malformed or its inputs changed."""


def sha256(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


@dataclass
class Project:
    """Everything that reproduces a result.

    Attributes
    ----------
    inputs : list of str
        Input paths (base first).
    settings : Settings
    edits : EditStack
    hashes : list of str
        SHA-256 of each input when the project was saved (empty for a new project).
    """

    inputs: list
    settings: Settings = field(default_factory=Settings)
    edits: EditStack = field(default_factory=EditStack)
    hashes: list = field(default_factory=list)

    def to_json(self, project_path) -> str:
        folder = Path(project_path).resolve().parent
        inputs = [{"path": os.path.relpath(Path(p).resolve(), folder), "sha256": sha256(p)} for p in self.inputs]
        return json.dumps({"schema": SCHEMA, "inputs": inputs, "settings": self.settings.to_dict(),
                           "edits": self.edits.to_list()}, indent=2) + "\n"


def save_project(project: Project, path, *, force: bool = False) -> None:
    from rtedit.io.safe_write import write_text
    write_text(path, project.to_json(path), force=force, inputs=tuple(project.inputs))


def load_project(path, *, check_hashes: bool = True) -> Project:
    """Read a project; relative input paths are taken from the project file's folder."""
    path = Path(path)
    try:
        d = json.loads(path.read_text(encoding="utf-8"))
    except OSError as e:
        raise ProjectError(f"{path}: cannot read project: {e.strerror}") from None
    except UnicodeDecodeError as e:
        raise ProjectError(f"{path}: not UTF-8 text (byte {e.start})") from None
    except json.JSONDecodeError as e:
        raise ProjectError(f"{path}:{e.lineno}:{e.colno}: not valid JSON: {e.msg}") from None
    schema = d.get("schema") if isinstance(d, dict) else None
    if schema not in (SCHEMA, OLD_SCHEMA):
        raise ProjectError(f"{path}: not an rtedit project (schema {schema!r}, expected {SCHEMA!r})")
    try:
        inputs = [str((path.resolve().parent / i["path"]).resolve()) for i in d["inputs"]]
        hashes = [str(i["sha256"]) for i in d["inputs"]]
        settings = Settings.from_dict(d["settings"]) if schema == SCHEMA else _settings_of_schema_1(d)
        project = Project(inputs, settings, EditStack.from_list(d.get("edits", [])), hashes)
    except SettingsError as e:
        raise ProjectError(f"{path}: {e}") from None
    except (KeyError, TypeError, ValueError, EditError) as e:
        raise ProjectError(f"{path}: malformed project ({type(e).__name__}: {e})") from None
    if check_hashes:
        for p, h in zip(project.inputs, project.hashes):
            if not os.path.exists(p):
                raise ProjectError(f"{path}: input {p} is missing")
            if sha256(p) != h:
                raise ProjectError(f"{path}: input {p} changed since the project was saved "
                                   f"(sha256 was {h[:12]}..., is {sha256(p)[:12]}...)")
    return project


def _settings_of_schema_1(d: dict) -> Settings:
    """Settings of a ``rtedit-project/1`` file (its transfer held the post-processing)."""
    dec = dict(d["decomposition"])
    transfer = d.get("transfer")
    post, pure = PostOptions(), bool(d.get("pure", False))
    if transfer is not None:
        transfer = dict(transfer)
        post = PostOptions(**transfer.pop("post", {}))
        pure = bool(transfer.pop("pure", pure))
        transfer = TransferSpec.from_dict(transfer)
    prepare = Preparation(facing=dec.get("facing", "auto"), drop_rest_pose=dec.get("drop_rest_pose", True),
                          resample=dec.get("resample", True), retarget=dec.get("retarget", True),
                          frames=tuple(None if i.get("frames") is None else tuple(i["frames"]) for i in d["inputs"]))
    decomposition = Decomposition(dec.get("n_components"), dec.get("variance") or 0.95,
                                  dec.get("representation", "points"), dec.get("seed", 0))
    out = replace(Settings(), prepare=prepare, decomposition=decomposition, transfer=transfer, post=post, pure=pure,
                  output_clip=int(d.get("output_clip", 0)))
    out.check()
    return out
