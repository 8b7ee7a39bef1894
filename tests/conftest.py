"""Shared fixtures: the real motion-capture clips and helpers.

Tests that need ``../shared/data`` skip with a reason when it is absent, and
fail instead when the environment variable ``CI`` is set.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
SHARED_DATA = Path(os.environ.get("RTEDIT_SHARED_DATA", REPO.parent / "shared" / "data"))
MOCAP = SHARED_DATA / "mocap"


def require(condition: bool, reason: str) -> None:
    """Skip when ``condition`` is false; under CI, fail instead."""
    if condition:
        return
    if os.environ.get("CI"):
        pytest.fail(f"required in CI: {reason}")
    pytest.skip(reason)


@pytest.fixture(scope="session")
def mocap() -> Path:
    """The folder of real clips (``cmu/``, ``xia/``)."""
    require(MOCAP.is_dir(), f"real motion capture not found at {MOCAP} (set RTEDIT_SHARED_DATA)")
    return MOCAP


def clip_path(mocap: Path, name: str) -> Path:
    path = mocap / name
    require(path.is_file(), f"clip {name} not found in {mocap}")
    return path


ALL_CLIPS = ["cmu/35_01.bvh", "cmu/35_17.bvh", "cmu/09_01.bvh", "cmu/139_33_first600.bvh",
             "xia/neutral_01_000.bvh", "xia/strutting_01_000.bvh", "xia/angry_13_000.bvh",
             "xia/depressed_13_000.bvh", "xia/neutral_16_000.bvh"]


def pytest_addoption(parser):
    parser.addoption("--update-goldens", action="store_true", help="rewrite the golden images in tests/golden")


@pytest.fixture(scope="session")
def gl_ctx():
    """One headless OpenGL context for the whole session (EGL, else OSMesa)."""
    from rtedit.errors import RteditError
    try:
        from rtedit.render.context import headless_context
        ctx = headless_context()
    except (RteditError, ImportError) as e:
        require(False, f"no headless OpenGL context: {e}")
    yield ctx
    ctx.release()


@pytest.fixture()
def gl(gl_ctx):
    """The session context, failing the test on any GL error before or after it."""
    before = gl_ctx.error  # reading the error also clears it
    assert before == "GL_NO_ERROR", f"GL error left by an earlier test: {before}"
    yield gl_ctx
    after = gl_ctx.error
    assert after == "GL_NO_ERROR", f"GL error: {after}"


@pytest.fixture(scope="module")
def display():
    """A virtual X display for the module's editor windows."""
    xvfb = shutil.which("Xvfb")
    require(xvfb is not None, "Xvfb is not installed (apt-get install xvfb)")
    for number in range(91, 120):
        if not Path(f"/tmp/.X11-unix/X{number}").exists() and not Path(f"/tmp/.X{number}-lock").exists():
            break
    proc = subprocess.Popen([xvfb, f":{number}", "-screen", "0", "1600x1000x24", "-nolisten", "tcp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for _ in range(100):
        if Path(f"/tmp/.X11-unix/X{number}").exists():
            break
        time.sleep(0.05)
    yield f":{number}"
    proc.terminate()
    proc.wait(timeout=10)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """Files the scenarios of one module share."""
    return tmp_path_factory.mktemp("gui")
