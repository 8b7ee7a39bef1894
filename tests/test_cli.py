"""The command line: real files, one-line errors, exit codes, outputs never over inputs."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import clip_path
from rtedit.cli import main

TINY = Path(__file__).parent / "data" / "tiny.bvh"


def run(*args, cwd=None):
    env = dict(os.environ)
    return subprocess.run([sys.executable, "-m", "rtedit", *args], capture_output=True, text=True, cwd=cwd, env=env)


def test_demo_writes_three_loadable_clips_and_prints_figures(tmp_path):
    r = run("demo", "--out", str(tmp_path / "d"))
    assert r.returncode == 0, r.stderr
    for style in ("walk", "run", "sneak"):
        assert style in r.stdout
        info = run("info", "--json", str(tmp_path / "d" / f"{style}.bvh"))
        assert json.loads(info.stdout)["joints"] == 31
    again = run("demo", "--out", str(tmp_path / "d"))
    assert again.returncode == 1 and again.stderr.count("\n") == 1 and "--force" in again.stderr
    assert run("demo", "--out", str(tmp_path / "d"), "--force").returncode == 0


def test_demo_json(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["style"] for r in rows] == ["walk", "run", "sneak"]
    assert rows[1]["flight_share"] > 0 and rows[2]["trunk_lean_deg"] > rows[0]["trunk_lean_deg"] + 15


def test_info_on_real_clip_flags_the_reference_pose(mocap, capsys):
    assert main(["info", "--json", str(clip_path(mocap, "cmu/35_01.bvh"))]) == 0
    info = json.loads(capsys.readouterr().out)
    assert (info["frames"], info["fps"], info["joints"], info["channels"]) == (359, 120.0, 31, 96)
    assert any("reference pose" in p for p in info["problems"])


@pytest.mark.parametrize("text,where", [
    ("HIERARCHY\nROOT Hips\n{\n\tOFSET 0 0 0\n", ":4:2: expected 'OFFSET'"),
    ("", ":1:1: empty file"),
])
def test_broken_file_is_one_line_and_exit_1(tmp_path, text, where):
    path = tmp_path / "broken.bvh"
    path.write_text(text)
    r = run("info", str(path))
    assert r.returncode == 1
    assert r.stderr.startswith(f"rtedit: error: {path}{where}")
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr


def test_usage_errors_exit_2():
    r = run("info")
    assert r.returncode == 2 and r.stderr.startswith("rtedit: error:") and r.stderr.count("\n") == 1
    r = run("frobnicate")
    assert r.returncode == 2 and "invalid choice" in r.stderr


def test_progress_is_not_printed_when_stderr_is_not_a_terminal(tmp_path):
    r = run("demo", "--out", str(tmp_path))
    assert r.stderr == ""


def test_usage_mistakes_exit_2_and_info_describes_what_it_can(tmp_path, capsys):
    """A --range after the last operation limits nothing (it was ignored); info on several files describes the
    readable ones and gives one line for each that is not; rtedit's own other NPZ files say where they belong."""
    from rtedit.edit.style_model import StyleModel  # noqa: F401  (the style file format exists)
    from rtedit.io import save
    from rtedit.synth import generate
    walk = tmp_path / "walk.bvh"
    save(generate("walk"), walk)
    assert main(["edit", str(walk), "--scale", "1:0", "--range", "10:50", "-o", str(tmp_path / "o.bvh")]) == 2
    assert "limits none: put it before the operations it limits" in capsys.readouterr().err
    model = tmp_path / "model.npz"
    assert main(["decompose", str(walk), "-o", str(model)]) == 0
    capsys.readouterr()
    assert main(["info", str(walk), str(model)]) == 1
    out, err = capsys.readouterr()
    assert out.startswith(f"{walk}: skeleton") and err.count("\n") == 1
    assert "it is a decomposition (rtedit edit --model" in err


def test_a_reader_that_leaves_early_stops_the_command_without_a_traceback(tmp_path):
    """``rtedit info *.bvh | head -1``: the pipe closes after the first line."""
    from rtedit.io import save
    from rtedit.synth import generate
    paths = []
    for i in range(40):
        paths.append(str(tmp_path / f"walk{i}.bvh"))
        save(generate("walk", cycles=1), paths[-1])
    info = subprocess.Popen([sys.executable, "-m", "rtedit", "info", *paths], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    info.stdout.readline()
    info.stdout.close()
    err = info.stderr.read().decode()
    assert info.wait(timeout=50) == 1
    assert "Traceback" not in err and err == "", err


def test_a_file_the_system_refuses_is_one_line(tmp_path, capsys):
    (tmp_path / "n.bvh").write_text("")
    assert main(["demo", "face", "--out", str(tmp_path / "n.bvh")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("rtedit: error: ") and "n.bvh" in err and err.count("\n") == 1, err


def test_an_option_is_never_read_as_the_start_of_a_longer_one(capsys):
    """``--components`` (decompose and apply) on edit was taken for ``--components-count``."""
    assert main(["edit", "x.bvh", "--components", "-o", "y.usd"]) == 2
    assert "unrecognized arguments: --components" in capsys.readouterr().err
