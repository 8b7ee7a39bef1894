"""Absurd numbers and structure in a BVH file are refused with ``path:line:col``, fast and in bounded memory."""

from __future__ import annotations

import resource
import subprocess
import sys
from pathlib import Path

import pytest

from rtedit.cli import main
from rtedit.errors import BVHParseError
from rtedit.io import load
from rtedit.io.bvh_reader import MAX_JOINTS

TINY = (Path(__file__).parent / "data" / "tiny.bvh").read_text()


def _write(tmp_path, text, name="t.bvh") -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def _error(tmp_path, text) -> BVHParseError:
    with pytest.raises(BVHParseError) as e:
        load(_write(tmp_path, text))
    return e.value


@pytest.mark.parametrize("frame_time", ["1e-320", "5e-324", "1e308", "1e-300", "1e4", "2e-6"])
def test_frame_rates_outside_the_readable_range(tmp_path, frame_time):
    e = _error(tmp_path, TINY.replace("Frame Time: .5", f"Frame Time: {frame_time}"))
    assert (e.line, e.col) == (27, 13) and "frames per second; rtedit reads 0.001 to 100000" in e.message


def test_the_edges_of_the_range_are_read(tmp_path):
    assert load(_write(tmp_path, TINY.replace("Frame Time: .5", "Frame Time: 1e-5"))).fps == 100000.0
    assert load(_write(tmp_path, TINY.replace("Frame Time: .5", "Frame Time: 1000"))).fps == pytest.approx(1e-3)


def test_a_base_with_an_absurd_frame_time_gives_one_line(tmp_path, capsys):
    base = _write(tmp_path, TINY.replace("Frame Time: .5", "Frame Time: 1e-300"), "base.bvh")
    style = _write(tmp_path, TINY, "style.bvh")
    assert main(["transfer", base, style, "-o", str(tmp_path / "out.bvh")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "base.bvh:27:13:" in err


@pytest.mark.parametrize("old,new,frame", [
    ("OFFSET 0 2 0", "OFFSET 0 1e308 0", 0),
    ("1 2 3 90 0 0", "1 1e308 3 90 0 0", 1),
    ("1 2 3 90 0 0", "1 2e12 3 90 0 0", 1),
])
def test_absurd_positions_name_the_file_and_frame(tmp_path, old, new, frame):
    e = _error(tmp_path, TINY.replace(old, new))
    assert e.path.endswith("t.bvh") and e.line == 28 + frame and f"from the origin in frame {frame}" in e.message
    assert "rtedit reads positions up to 1e+12" in e.message


def test_info_never_prints_an_infinite_height(tmp_path, capsys):
    path = _write(tmp_path, TINY.replace("OFFSET 0 2 0", "OFFSET 0 1e308 0").replace("1 2 3", "1 1e308 3"))
    assert main(["info", path]) == 1
    assert "inf" not in capsys.readouterr().out


def test_zero_frames(tmp_path):
    text = TINY.replace("Frames: 2", "Frames: 0")
    text = text[: text.index("Frame Time: .5") + len("Frame Time: .5")] + "\n"
    e = _error(tmp_path, text)
    assert (e.line, e.col) == (26, 9) and "at least one frame" in e.message


def _chain(n_joints: int) -> str:
    out = ["HIERARCHY", "ROOT J0", "{", "OFFSET 0 0 0", "CHANNELS 3 Zrotation Xrotation Yrotation"]
    for i in range(1, n_joints):
        out += [f"JOINT J{i}", "{", "OFFSET 0 1 0", "CHANNELS 1 Zrotation"]
    out += ["End Site", "{", "OFFSET 0 1 0", "}"] + ["}"] * n_joints
    return "\n".join(out + ["MOTION", "Frames: 1", "Frame Time: 0.04", " ".join(["0"] * (n_joints + 2))]) + "\n"


def test_absurd_nesting_is_refused_at_the_joint_past_the_limit(tmp_path):
    e = _error(tmp_path, _chain(50_000))
    assert "more than 10000 joints" in e.message and (e.line, e.col) == (6 + 4 * (MAX_JOINTS - 1), 7)
    assert load(_write(tmp_path, _chain(2_000))).skeleton.n_joints == 2_001


HUGE_LINES = r"""
import resource, sys
from rtedit.errors import RteditError
from rtedit.io import load
try:
    load(sys.argv[1])
except RteditError as e:
    print(e)
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024)
"""


def test_a_file_of_a_few_enormous_lines_is_refused_in_bounded_memory(tmp_path):
    """Three 20 MB motion lines for nine channels: refused at the first, in under 3x the file's size."""
    path = tmp_path / "huge.bvh"
    head = TINY[: TINY.index("Frames: 2")] + "Frames: 3\nFrame Time: .5\n"
    with open(path, "w") as f:
        f.write(head)
        for _ in range(3):
            f.write("1.0 " * 5_000_000 + "\n")
    size = path.stat().st_size
    baseline = subprocess.run([sys.executable, "-c", HUGE_LINES, str(tmp_path / "missing.bvh")],
                              capture_output=True, text=True, check=False)
    run = subprocess.run([sys.executable, "-c", HUGE_LINES, str(path)], capture_output=True, text=True,
                         timeout=30, check=True)
    message, peak = run.stdout.strip().split("\n")
    assert message.endswith("huge.bvh:28:833: motion line of 20000000 characters: 12 channel values cannot be "
                            "that long")
    start = int(baseline.stdout.strip().split("\n")[-1])
    assert int(peak) - start < 3 * size, (int(peak) - start) / size
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss > 0
