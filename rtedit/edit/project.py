"""Project files: inputs (relative paths with SHA-256), decomposition settings and edit records.

Replaying a project gives the exact same result; an input that changed
since the project was saved is reported, never silently used.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

from rtedit.edit.stack import EditStack
from rtedit.edit.transfer import TransferSpec
from rtedit.errors import RteditError

SCHEMA = "rtedit-project/1"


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
    """Everything that reproduces an edit.

    Attributes
    ----------
    inputs : list of str
        Absolute input paths (base first).
    frames : list of (start, stop) or None
        A frame range per input (``None`` for the whole clip).
    decomposition : dict
        ``n_components``, ``variance``, ``representation``, ``seed``, ``facing``,
        ``drop_rest_pose``, ``resample``, ``retarget``.
    edits : EditStack
    transfer : TransferSpec or None
    pure : bool
    output_clip : int
    hashes : list of str
        SHA-256 of each input when the project was saved (empty for a new project).
    """

    inputs: list
    frames: list = None
    decomposition: dict = field(default_factory=lambda: {"n_components": 5, "representation": "points", "seed": 0})
    edits: EditStack = field(default_factory=EditStack)
    transfer: TransferSpec | None = None
    pure: bool = False
    output_clip: int = 0
    hashes: list = field(default_factory=list)

    def __post_init__(self):
        if self.frames is None:
            self.frames = [None] * len(self.inputs)

    def to_json(self, project_path) -> str:
        folder = Path(project_path).resolve().parent
        inputs = []
        for p, r in zip(self.inputs, self.frames):
            inputs.append({"path": os.path.relpath(Path(p).resolve(), folder), "sha256": sha256(p),
                           "frames": None if r is None else list(r)})
        return json.dumps({"schema": SCHEMA, "inputs": inputs, "decomposition": self.decomposition,
                           "edits": self.edits.to_list(),
                           "transfer": None if self.transfer is None else self.transfer.to_dict(),
                           "pure": self.pure, "output_clip": self.output_clip}, indent=2) + "\n"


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
    except json.JSONDecodeError as e:
        raise ProjectError(f"{path}:{e.lineno}:{e.colno}: not valid JSON: {e.msg}") from None
    if not isinstance(d, dict) or d.get("schema") != SCHEMA:
        raise ProjectError(f"{path}: not an rtedit project (schema {d.get('schema') if isinstance(d, dict) else None!r}, "
                           f"expected {SCHEMA!r})")
    try:
        inputs = [str((path.resolve().parent / i["path"]).resolve()) for i in d["inputs"]]
        hashes = [i["sha256"] for i in d["inputs"]]
        frames = [None if i.get("frames") is None else tuple(i["frames"]) for i in d["inputs"]]
        project = Project(inputs, frames, dict(d["decomposition"]), EditStack.from_list(d.get("edits", [])),
                          None if d.get("transfer") is None else TransferSpec.from_dict(d["transfer"]),
                          bool(d.get("pure", False)), int(d.get("output_clip", 0)), hashes)
    except (KeyError, TypeError, ValueError) as e:
        raise ProjectError(f"{path}: malformed project ({type(e).__name__}: {e})") from None
    if check_hashes:
        for p, h in zip(project.inputs, project.hashes):
            if not os.path.exists(p):
                raise ProjectError(f"{path}: input {p} is missing")
            if sha256(p) != h:
                raise ProjectError(f"{path}: input {p} changed since the project was saved "
                                   f"(sha256 was {h[:12]}..., is {sha256(p)[:12]}...)")
    return project


def build(project: Project, load_model=None):
    """Decompose the project's inputs and replay its edits.

    Returns
    -------
    model : MotionICA
    edited : EditResult
    result : Motion or PointMotion
        The output clip after the edits (and the transfer, if any).
    extra : dict
        The transfer's figures, or an empty dict.
    """
    from rtedit.decompose import MotionICA
    from rtedit.decompose.features import features
    from rtedit.decompose.prepare import join
    from rtedit.edit.result import clip_result
    from rtedit.edit.transfer import stylise
    from rtedit.io import load
    from rtedit.motion.motion import Motion

    data = [load(p) for p in project.inputs]
    dec = project.decomposition
    if all(isinstance(m, Motion) for m in data):
        fd = join(data, representation=dec.get("representation", "points"), ranges=project.frames,
                  names=tuple(Path(p).name for p in project.inputs), facing=dec.get("facing", "auto"),
                  drop_rest_pose=dec.get("drop_rest_pose", True), resample=dec.get("resample", True),
                  retarget_to_base=dec.get("retarget", True))
    elif len(data) == 1:
        fd = features(data[0])
    else:
        raise ProjectError("joining several marker or particle files is not supported in a project")
    model = MotionICA(dec.get("n_components"), variance=dec.get("variance", 0.95),
                      representation=dec.get("representation", "points"), random_state=dec.get("seed", 0)).fit(fd)
    edited = project.edits.replay(model, pure=project.pure, load_model=load_model)
    if project.transfer is not None:
        tr = stylise(model, project.transfer, edited)
        return model, edited, tr.motion, tr.summary()
    if not project.edits.records and isinstance(data[project.output_clip], Motion):
        return model, edited, data[project.output_clip], {}
    return model, edited, clip_result(model, edited.x, project.output_clip), {}
