"""Recently opened files and projects, kept in the state folder (newest first)."""

from __future__ import annotations

import json

from rtedit.app.session import state_folder

KEPT = 10


def _path():
    return state_folder() / "recent.json"


def recent() -> list[list[str]]:
    """Path lists opened before (each a project or the motion files opened together)."""
    try:
        items = json.loads(_path().read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    return [list(map(str, i)) for i in items if isinstance(i, list)] if isinstance(items, list) else []


def remember(paths: list[str]) -> None:
    items = [list(paths)] + [i for i in recent() if i != list(paths)]
    try:
        _path().write_text(json.dumps(items[:KEPT]), encoding="utf-8")
    except OSError:
        pass  # a read-only state folder costs the list, not the editor
