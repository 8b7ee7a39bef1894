"""``rtedit render`` end to end with no display, and its bad input."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import clip_path, require
from rtedit.io.bvh_writer import write_bvh
from rtedit.render.encode import frame_count
from rtedit.synth import generate


def run(*args):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    return subprocess.run([sys.executable, "-m", "rtedit", "render", *args], capture_output=True, text=True, env=env)


@pytest.fixture()
def walk(tmp_path):
    path = tmp_path / "walk.bvh"
    write_bvh(generate("walk", cycles=1), path)
    return str(path)


def test_png_of_a_real_clip(gl_ctx, mocap, tmp_path):
    from PIL import Image
    out = tmp_path / "f.png"
    r = run(str(clip_path(mocap, "cmu/35_01.bvh")), "-o", str(out), "--frame", "50", "--size", "320x180")
    assert r.returncode == 0, r.stderr
    img = Image.open(out)
    assert img.size == (320, 180) and oct(os.stat(out).st_mode & 0o777) != "0o600"


def test_mp4_and_gif(gl_ctx, walk, tmp_path):
    import imageio.v3 as iio
    mp4, gif = tmp_path / "w.mp4", tmp_path / "w.gif"
    assert run(walk, "-o", str(mp4), "--size", "192x108").returncode == 0
    meta = iio.immeta(mp4)
    frames = iio.imread(mp4)
    duration = (generate("walk", cycles=1).n_frames - 1) / 120
    assert meta["codec"] == "h264" and "yuv420p" in meta["pix_fmt"] and meta["fps"] == 30
    assert frames.shape[0] == frame_count(duration, 30) and frames.shape[1:3] == (108, 192)
    assert run(walk, "-o", str(gif)).returncode == 0
    g = iio.imread(gif, index=None)
    assert g.shape[1:3] == (360, 640) and g.shape[0] == frame_count(duration, 25)


def test_component_grid_from_a_model_and_a_project(gl_ctx, walk, tmp_path):
    from rtedit.cli import main
    model, proj = tmp_path / "m.npz", tmp_path / "p.json"
    sneak = tmp_path / "sneak.bvh"
    write_bvh(generate("sneak", cycles=1), sneak)
    assert main(["decompose", walk, str(sneak), "-k", "4", "-o", str(model)]) == 0
    assert run(str(model), "-o", str(tmp_path / "g.png"), "--size", "384x216").returncode == 0
    assert main(["transfer", walk, str(sneak), "-o", str(tmp_path / "t.bvh"), "--project", str(proj)]) == 0
    assert run(str(proj), "-o", str(tmp_path / "p.png"), "--size", "320x180").returncode == 0
    assert run(str(proj), "--components", "-o", str(tmp_path / "pg.png"), "--size", "384x216").returncode == 0


@pytest.mark.parametrize("args,message", [
    (["-o", "{tmp}/x.jpg"], "unknown output type '.jpg'"),
    (["-o", "{tmp}/nofolder/x.png"], "does not exist"),
    (["-o", "{tmp}/x.png", "--frame", "100000"], "--frame 100000 is past the end"),
    (["-o", "{tmp}/x.mp4", "--size", "321x180"], "even width and height"),
    (["-o", "{tmp}/x.png", "--size", "big"], "WIDTHxHEIGHT"),
    (["-o", "{tmp}/x.png", "--camera", "sideways"], "unknown camera 'sideways'"),
])
def test_bad_input_is_one_line(gl_ctx, walk, tmp_path, args, message):
    r = run(walk, *[a.replace("{tmp}", str(tmp_path)) for a in args])
    assert r.returncode in (1, 2) and message in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr


def test_unwritable_output(gl_ctx, walk):
    """A folder where no one can make a file, root included (CI runs as root): one line, nothing rendered."""
    require(Path("/proc").is_dir(), "no /proc: a folder closed to root too is Linux's")
    r = run(walk, "-o", "/proc/x.png")
    assert r.returncode == 1 and "/proc is not writable" in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr


def test_output_never_overwrites_an_input(gl_ctx, walk):
    r = run(walk, "-o", walk.replace(".bvh", ".png"))
    assert r.returncode == 0
    r = run(walk, "-o", walk.replace(".bvh", ".png"))
    assert r.returncode == 1 and "--force" in r.stderr


def test_a_damaged_npz_is_one_line_not_a_traceback(tmp_path, capsys):
    from rtedit.cli import main
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"PK\x03\x04garbage")
    assert main(["render", str(bad), "-o", str(tmp_path / "x.png")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad.npz: byte 11: not an NPZ (zip) archive" in err
