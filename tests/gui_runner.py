"""Running GUI scenarios: each in its own editor process on the test module's virtual display."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).parent / "gui_scenarios.py"


def scenario(name: str, display: str, workdir: Path, state_home: Path, expect_code: int = 0) -> dict:
    """Run one scenario (``NAME`` of gui_scenarios.py, or ``MODULE.NAME`` of gui_scenarios_MODULE.py)
    in its own editor process and return what it recorded."""
    env = dict(os.environ, DISPLAY=display, XDG_STATE_HOME=str(state_home))
    r = subprocess.run([sys.executable, str(SCRIPT), name, str(workdir)], env=env, capture_output=True, text=True,
                       timeout=300)
    if expect_code:
        assert r.returncode == expect_code, r.stderr[-3000:]
        return {}
    out = workdir / f"{name}.json"
    assert r.returncode == 0 and out.exists(), f"scenario {name} failed:\n{r.stdout[-2000:]}\n{r.stderr[-3000:]}"
    result = json.loads(out.read_text())
    assert "exception" not in result, result["exception"]
    return result
