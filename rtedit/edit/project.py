"""Project files: inputs (relative paths with SHA-256), settings and edit records.

Replaying a project gives the exact same result; an input that changed
since the project was saved is reported, never silently used. Files of the
first schema (``rtedit-project/1``: decomposition, transfer and ``pure`` at
the top) are read too.
"""

from __future__ import annotations

import bisect
import json
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from rtedit.edit.operations import EditError
from rtedit.edit.settings import Settings, SettingsError
from rtedit.edit.stack import EditStack
from rtedit.errors import RteditError
from rtedit.io.input_hash import input_sha256

SCHEMA = "rtedit-project/2"
OLD_SCHEMA = "rtedit-project/1"


class ProjectError(RteditError):
    """A project file is malformed or its inputs changed."""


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
        inputs = [{"path": os.path.relpath(Path(p).resolve(), folder), "sha256": input_sha256(p)} for p in self.inputs]
        return json.dumps({"schema": SCHEMA, "inputs": inputs, "settings": self.settings.to_dict(),
                           "edits": self.edits.to_list()}, indent=2) + "\n"


def save_project(project: Project, path, *, force: bool = False) -> None:
    from rtedit.io.safe_write import write_text
    write_text(path, project.to_json(path), force=force, inputs=tuple(project.inputs))


def load_project(path, *, check_hashes: bool = True) -> Project:
    """Read a project; relative input paths are taken from the project file's folder.

    Raises
    ------
    ProjectError
        ``path:line:col: what`` for every problem of the file: bytes that
        are not UTF-8, JSON that is not strict JSON (no NaN, Infinity,
        numbers out of range or nesting past :data:`MAX_DEPTH`), a setting or
        edit record of the wrong type or out of range, an input that is
        missing or changed (at its path or hash).
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as e:
        raise ProjectError(f"{path}: cannot read project: {e.strerror}") from None
    doc = _Json(data, str(path))
    d = doc.value
    if not isinstance(d, dict):
        doc.fail((), f"not an rtedit project (a JSON {_kind(d)}, expected an object with 'schema')")
    schema = d.get("schema")
    if schema not in (SCHEMA, OLD_SCHEMA):
        doc.fail(("schema",), f"not an rtedit project (schema {schema!r}, expected {SCHEMA!r})")
    known = _TOP_KEYS[schema]
    unknown = sorted(set(d) - known)
    if unknown:
        doc.fail((unknown[0],), f"unknown project key {unknown[0]!r} (known: {', '.join(sorted(known))})")
    inputs = doc.need(("inputs",), list, "a list of {path, sha256} objects")
    paths, hashes = [], []
    for i, item in enumerate(inputs):
        doc.need(("inputs", i), dict, "an object with 'path' and 'sha256'")
        allowed = {"path", "sha256"} | ({"frames"} if schema == OLD_SCHEMA else set())
        extra = sorted(set(item) - allowed)
        if extra:
            doc.fail(("inputs", i, extra[0]), f"unknown input key {extra[0]!r} (known: {', '.join(sorted(allowed))})")
        p = doc.need(("inputs", i, "path"), str, "a file path")
        h = doc.need(("inputs", i, "sha256"), str, "a SHA-256 in hex")
        if not p or "\x00" in p:
            doc.fail(("inputs", i, "path"), f"inputs[{i}].path must be a file path, not {p!r}")
        paths.append(str((path.resolve().parent / p).resolve()))
        hashes.append(h)
    if schema == SCHEMA:
        try:
            settings = Settings.from_dict(d.get("settings", {}))
        except SettingsError as e:
            doc.fail(("settings",) + e.key, str(e))
    else:
        settings = _settings_of_schema_1(d, doc)
    edits = doc.need(("edits",), list, "a list of edit records") if "edits" in d else []
    project = Project(paths, settings, EditStack([_record(doc, i, r) for i, r in enumerate(edits)]), hashes)
    if check_hashes:
        for i, (p, h) in enumerate(zip(project.inputs, project.hashes)):
            try:
                got = input_sha256(p)
            except OSError:
                doc.fail(("inputs", i, "path"), f"input {p} is missing")
            except RteditError as e:
                doc.fail(("inputs", i, "path"), f"input {p} cannot be read: {e}")
            if got != h:
                doc.fail(("inputs", i, "sha256"), f"input {p} changed since the project was saved "
                                                 f"(sha256 was {h[:12]}..., is {got[:12]}...)")
    return project


MAX_DEPTH = 32    # nesting of a project file's JSON (rtedit writes 5)
_TOP_KEYS = {SCHEMA: {"schema", "inputs", "settings", "edits"},
             OLD_SCHEMA: {"schema", "inputs", "decomposition", "transfer", "pure", "output_clip", "edits"}}
_FIELD_TYPES = {"int": ((int,), "a whole number"), "float": ((int, float), "a number"), "str": ((str,), "text")}


def _kind(v) -> str:
    return {dict: "object", list: "list", str: "string", bool: "true/false", type(None): "null"}.get(type(v), "number")


def _record(doc: "_Json", i: int, r) -> object:
    """Edit record ``i``, each field's type checked against the record's dataclass."""
    from dataclasses import fields
    from rtedit.edit.operations import RECORDS, from_dict
    key = ("edits", i)
    doc.need(key, dict, "an edit record (an object with 'op')")
    op = r.get("op")
    if not isinstance(op, str) or op not in RECORDS:
        doc.fail(key + ("op",) if "op" in r else key,
                 f"edits[{i}]: unknown edit operation {op!r}; known: {', '.join(RECORDS)}")
    types = {f.name: str(f.type) for f in fields(RECORDS[op])}
    for name, value in r.items():
        if name == "op":
            continue
        if name not in types:
            doc.fail(key + (name,), f"edits[{i}]: edit {op!r} has no field {name!r} (fields: {', '.join(types)})")
        t = types[name]
        if value is None and "None" in t:
            continue
        if t.startswith("tuple"):
            if not (isinstance(value, list) and all(_number(v) for v in value)):
                doc.fail(key + (name,), f"edits[{i}].{name} must be a list of numbers, not {_shown(value)}")
        elif t in _FIELD_TYPES:
            kinds, what = _FIELD_TYPES[t]
            if not isinstance(value, kinds) or isinstance(value, bool):
                doc.fail(key + (name,), f"edits[{i}].{name} must be {what}, not {_shown(value)}")
    try:
        return from_dict(r)
    except EditError as e:
        doc.fail(key, f"edits[{i}]: {e}")


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _shown(v) -> str:
    text = json.dumps(v) if not isinstance(v, str) else repr(v)
    return text if len(text) <= 60 else text[:57] + "..."


_WS = re.compile(r"[ \t\n\r]*")
_NUMBER = re.compile(r"-?(?:0|[1-9]\d*)(\.\d+)?([eE][-+]?\d+)?")
_LITERALS = (("true", True), ("false", False), ("null", None))


class _Json:
    """Strict JSON with the line and column of every value, for messages that say where.

    ``places`` maps a key path (``("settings", "prepare", "frames", 0)``)
    to the offset where that value starts. NaN, Infinity, numbers beyond
    float range, whole numbers beyond 64 bits, lone surrogates, repeated
    keys and nesting deeper than :data:`MAX_DEPTH` are refused.
    """

    def __init__(self, data: bytes, path: str):
        self.path = path
        self.places: dict = {}   # key path -> offset of the value
        self.keys: dict = {}     # key path -> offset of the key's name
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as e:
            line = data.count(b"\n", 0, e.start) + 1
            col = e.start - (data.rfind(b"\n", 0, e.start) + 1) + 1
            raise ProjectError(f"{path}:{line}:{col}: not UTF-8 text (byte {e.start})") from None
        self.text = text[1:] if text.startswith("\ufeff") else text
        self.starts = [0] + [m.end() for m in re.finditer("\n", self.text)]
        pos = self._ws(0)
        self.value, pos = self._value(pos, (), 0)
        pos = self._ws(pos)
        if pos < len(self.text):
            self._fail_at(pos, f"not valid JSON: extra data after the project's object, found {self.text[pos]!r}")

    def where(self, pos: int) -> tuple[int, int]:
        line = bisect.bisect_right(self.starts, pos)
        return line, pos - self.starts[line - 1] + 1

    def _fail_at(self, pos: int, message: str):
        line, col = self.where(pos)
        raise ProjectError(f"{self.path}:{line}:{col}: {message}")

    def fail(self, key: tuple, message: str):
        """Raise at the value at ``key`` (or the nearest enclosing one the file has)."""
        key = tuple(key)
        while key not in self.places:
            key = key[:-1]
        self._fail_at(self.places[key], message)

    def need(self, key: tuple, kind: type, what: str):
        """The value at ``key`` (which must exist and be a ``kind``)."""
        value = self.value
        for k in key:
            if not (isinstance(value, dict) and k in value) and not (isinstance(value, list) and isinstance(k, int)
                                                                    and k < len(value)):
                self.fail(key, f"{_dotted(key)} is missing")
            value = value[k]
        if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
            self.fail(key, f"{_dotted(key)} must be {what}, not {_shown(value)}")
        return value

    def _ws(self, pos: int) -> int:
        return _WS.match(self.text, pos).end()

    def _value(self, pos: int, key: tuple, depth: int):
        text = self.text
        self.places[key] = pos
        if pos >= len(text):
            self._fail_at(pos, "not valid JSON: the file ends where a value should be")
        c = text[pos]
        if c in "{[":
            if depth >= MAX_DEPTH:
                self._fail_at(pos, f"not valid JSON for a project: nested deeper than {MAX_DEPTH} levels")
            return (self._object if c == "{" else self._array)(pos, key, depth + 1)
        if c == '"':
            return self._string(pos)
        m = _NUMBER.match(text, pos)
        if m and m.end() > pos:
            return self._number(m, pos), m.end()
        for word, value in _LITERALS:
            if text.startswith(word, pos):
                return value, pos + len(word)
        found = re.match(r"-?[A-Za-z]+", text[pos:pos + 12])
        shown = found.group() if found else text[pos]
        self._fail_at(pos, f"not valid JSON: expected a value, found {shown!r}")

    def _number(self, m, pos: int):
        if m.group(1) or m.group(2):
            value = float(m.group())
            if not math.isfinite(value):
                self._fail_at(pos, f"number {m.group()[:30]} is out of range")
            return value
        if len(m.group()) > 20 or not -2 ** 63 <= int(m.group()) < 2 ** 63:
            self._fail_at(pos, f"whole number {m.group()[:30]}{'...' if len(m.group()) > 30 else ''} is too large "
                               "(rtedit reads 64-bit whole numbers)")
        return int(m.group())

    def _string(self, pos: int):
        try:
            value, end = json.decoder.scanstring(self.text, pos + 1, True)
        except json.JSONDecodeError as e:
            self._fail_at(e.pos, f"not valid JSON: {e.msg}")
        try:
            value.encode("utf-8")
        except UnicodeEncodeError as e:
            self._fail_at(pos, f"text with a lone surrogate (character {e.start + 1}), which no file name or "
                               "setting holds")
        return value, end

    def _object(self, pos: int, key: tuple, depth: int):
        out = {}
        pos = self._ws(pos + 1)
        if self.text.startswith("}", pos):
            return out, pos + 1
        while True:
            if not self.text.startswith('"', pos):
                self._fail_at(pos, "not valid JSON: expected a key in double quotes")
            k, end = self._string(pos)
            if k in out:
                first = self.where(self.keys[key + (k,)])[0]
                self._fail_at(pos, f"key {k!r} appears twice in this object (first on line {first})")
            self.keys[key + (k,)] = pos
            pos = self._ws(end)
            if not self.text.startswith(":", pos):
                self._fail_at(pos, "not valid JSON: expected ':' after the key")
            out[k], pos = self._value(self._ws(pos + 1), key + (k,), depth)
            pos = self._ws(pos)
            if self.text.startswith("}", pos):
                return out, pos + 1
            if not self.text.startswith(",", pos):
                self._fail_at(pos, "not valid JSON: expected ',' or '}'")
            pos = self._ws(pos + 1)

    def _array(self, pos: int, key: tuple, depth: int):
        out = []
        pos = self._ws(pos + 1)
        if self.text.startswith("]", pos):
            return out, pos + 1
        while True:
            value, pos = self._value(pos, key + (len(out),), depth)
            out.append(value)
            pos = self._ws(pos)
            if self.text.startswith("]", pos):
                return out, pos + 1
            if not self.text.startswith(",", pos):
                self._fail_at(pos, "not valid JSON: expected ',' or ']'")
            pos = self._ws(pos + 1)


def _dotted(key: tuple) -> str:
    out = ""
    for k in key:
        out += f"[{k}]" if isinstance(k, int) else (f".{k}" if out else str(k))
    return out


def _settings_of_schema_1(d: dict, doc: "_Json") -> Settings:
    """Settings of a ``rtedit-project/1`` file (its transfer held the post-processing).

    The file's values are put where schema 2 keeps them and read by
    :meth:`Settings.from_dict`; an error is placed at the schema-1 key.
    """
    dec = doc.need(("decomposition",), dict, "an object")
    transfer = d.get("transfer")
    post, pure = {}, d.get("pure", False)
    if transfer is not None:
        transfer = dict(doc.need(("transfer",), dict, "an object or null"))
        post = transfer.pop("post", {})
        pure = transfer.pop("pure", pure)
    frames = [item.get("frames") for item in d["inputs"]]
    prepare = {k: dec[k] for k in ("facing", "drop_rest_pose", "resample", "retarget") if k in dec}
    decomposition = {k: dec[k] for k in ("n_components", "representation", "seed") if k in dec}
    decomposition["variance"] = dec.get("variance") or 0.95
    settings = {"prepare": dict(prepare, frames=frames), "decomposition": decomposition, "transfer": transfer,
                "post": post, "pure": pure, "output_clip": d.get("output_clip", 0)}
    try:
        return Settings.from_dict(settings)
    except SettingsError as e:
        doc.fail(_schema_1_key(e.key, "pure" in (d.get("transfer") or {})), str(e))


def _schema_1_key(key: tuple, pure_in_transfer: bool) -> tuple:
    """Where a schema-2 settings key was in a schema-1 file."""
    if key[:2] == ("prepare", "frames"):
        return ("inputs", key[2], "frames") + key[3:] if len(key) > 2 else ("inputs",)
    if key[:1] == ("prepare",):
        return ("decomposition",) + key[1:]
    if key[:1] == ("post",):
        return ("transfer", "post") + key[1:]
    if key[:1] == ("pure",) and pure_in_transfer:
        return ("transfer", "pure")
    return key
