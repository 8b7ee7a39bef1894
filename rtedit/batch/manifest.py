"""The manifest of an output folder: what each input became, so that a rerun does only what changed.

``OUTDIR/manifest.jsonl`` holds one JSON object a line, appended (and
flushed) as each clip finishes: the clip's name in the library, its
input's SHA-256, the key of the settings, its output and the output's
SHA-256, or its error. The last line about a clip is what holds; a line cut
short by a crash is ignored. Each run first writes a line with its settings
in full.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from rtedit.io.input_hash import input_sha256

FILE = "manifest.jsonl"


def settings_key(settings: dict) -> str:
    """A short hash of JSON-ready settings (keys sorted), the same in every run that gives them."""
    text = json.dumps(settings, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


class Manifest:
    """The manifest of ``outdir``, read when opened and appended to by :meth:`record`.

    Parameters
    ----------
    outdir : Path
    settings : dict
        This run's settings, JSON-ready (their :func:`settings_key` tells runs apart).
    """

    def __init__(self, outdir: Path, settings: dict):
        self.path = Path(outdir) / FILE
        self.settings, self.key = settings, settings_key(settings)
        self.entries: dict[str, dict] = {}
        if self.path.is_file():
            with open(self.path, encoding="utf-8") as f:
                for line in f:
                    try:
                        entry = json.loads(line)
                    except json.JSONDecodeError:
                        continue
                    if isinstance(entry, dict) and "clip" in entry:
                        self.entries[entry["clip"]] = entry
        self._file = None

    def is_done(self, rel: str, sha256: str, output: Path) -> bool:
        """Whether ``rel`` was done from this very input with these settings and its output is still the
        file written then."""
        e = self.entries.get(rel)
        return (e is not None and e.get("status") == "done" and e.get("sha256") == sha256
                and e.get("settings") == self.key and output.is_file()
                and input_sha256(output) == e.get("output_sha256"))

    def _append(self, entry: dict) -> None:
        if self._file is None:
            self._file = open(self.path, "a", encoding="utf-8")
            self._append({"run": self.key, "settings": self.settings})
        self._file.write(json.dumps(entry, allow_nan=False, default=_plain) + "\n")
        self._file.flush()  # in the system's hands: a killed or interrupted client loses no line

    def record(self, rel: str, sha256: str, result: dict) -> dict:
        """Append what became of ``rel`` (``result`` holds ``output`` and ``output_sha256``, or ``error``)."""
        entry = {"clip": rel, "sha256": sha256, "settings": self.key,
                 "status": "failed" if result.get("error") else "done", **result}
        self._append(entry)
        self.entries[rel] = entry
        return entry

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None


def _plain(v):
    """Numbers NumPy hands back, as JSON numbers."""
    import numpy as np
    if isinstance(v, np.generic):
        return v.item()
    raise TypeError(f"{type(v).__name__} is not JSON-ready")
