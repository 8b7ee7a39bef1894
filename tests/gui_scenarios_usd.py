"""GUI scenario of the USD export: the editor's File panel writes the result as USD."""

from __future__ import annotations

import sys
from pathlib import Path

from gui_scenarios import settle, show
from rtedit.io import save


def scenario_export(ctx, app, out):
    """Type a .usda path into Export, press it; the processed result is also written as NPZ to compare."""
    s = app.session
    settle(ctx, app)
    folder = Path(sys.argv[2])  # the scenario's folder (gui_scenarios.py runs as __main__)
    path = folder / "from_editor.usda"
    show(ctx, "File")
    ctx.item_input_value("**/##export", str(path))
    ctx.item_click("**/Export")
    ctx.yield_(3)
    s.wait()
    out["exists"] = path.exists()
    out["errors"] = list(s.errors)
    out["messages"] = list(s.messages)[-3:]
    save(s.results.processed, folder / "processed.npz", force=True)
