"""The frame overlay of ``rtedit render --frame-overlay`` (issue 11, item 12): the frame
number and time in the bottom-left corner, drawn into the image, and nothing else changed."""

from __future__ import annotations

import numpy as np
import pytest

from golden_images import compare
from rtedit.io.bvh_writer import write_bvh
from rtedit.render.overlay import caption_image, corner, frame_caption, overlay_scale
from rtedit.synth import generate
from test_render_cli import run


@pytest.fixture()
def update(request):
    return request.config.getoption("--update-goldens")


@pytest.fixture()
def walk(tmp_path):
    path = tmp_path / "walk.bvh"
    write_bvh(generate("walk", cycles=1), path)
    return str(path)


def _caption_box(size, text):
    cap = caption_image(text, overlay_scale(size[1]))
    x, y = corner(size, (cap.shape[1], cap.shape[0]))
    return x, y, cap


def test_png_with_the_overlay_differs_in_its_corner_only(gl_ctx, walk, tmp_path, update):
    from PIL import Image
    plain, marked = tmp_path / "plain.png", tmp_path / "marked.png"
    for out, extra in ((plain, []), (marked, ["--frame-overlay"])):
        r = run(walk, "-o", str(out), "--frame", "60", "--size", "640x360", *extra)
        assert r.returncode == 0, r.stderr
    a, b = (np.asarray(Image.open(p).convert("RGB")).astype(int) for p in (plain, marked))
    text = frame_caption(60, 120.0)
    assert text == "frame 60  0.50 s"
    x, y, cap = _caption_box((640, 360), text)
    changed = np.abs(a - b).max(axis=-1) > 0
    inside = np.zeros_like(changed)
    inside[y:y + cap.shape[0], x:x + cap.shape[1]] = True
    assert changed[inside].mean() > 0.3 and not changed[~inside].any()
    assert x < 20 and y + cap.shape[0] > 360 - 20  # the bottom-left corner
    corner_px = b[y:y + cap.shape[0], x:x + cap.shape[1]].astype(np.uint8)
    compare("frame_overlay_60", corner_px, update, pixel_threshold=8, max_share=0.0, max_mean=0.1)
    np.testing.assert_array_equal(corner_px, cap)


def test_every_video_frame_carries_its_own_number(gl_ctx, walk, tmp_path):
    import imageio.v3 as iio
    out = tmp_path / "w.gif"
    r = run(walk, "-o", str(out), "--size", "320x180", "--fps", "24", "--frame-overlay")
    assert r.returncode == 0, r.stderr
    frames = iio.imread(out, index=None)[..., :3].astype(int)
    for i in (0, 7, len(frames) - 1):
        frame = round(min(i / 24 * 120, generate("walk", cycles=1).n_frames - 1))
        x, y, cap = _caption_box((320, 180), frame_caption(frame, 120.0))
        got = frames[i, y:y + cap.shape[0], x:x + cap.shape[1]]
        assert np.abs(got - cap).max() < 24, f"video frame {i} does not read {frame_caption(frame, 120.0)!r}"


def test_caption_glyphs_are_distinct_and_text_is_clipped_to_small_images():
    from rtedit.render.overlay import GLYPHS, draw_caption
    masks = {c: np.array([[ch == "#" for ch in row] for row in rows]) for c, rows in GLYPHS.items()}
    assert all(m.shape == (7, 5) for m in masks.values())
    digits = [masks[d].tobytes() for d in "0123456789"]
    assert len(set(digits)) == 10
    tiny = np.zeros((20, 40, 3), np.uint8)
    out = draw_caption(tiny, "frame 123456  10.29 s")
    assert out.shape == tiny.shape and out.any() and not tiny.any()
