"""rtedit batch render on a real local Dask cluster: a preview per clip and an index.html that a real
headless Chromium shows with no errors and every preview displayed."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from batch_browser import CHROMIUM, check_page
from batch_runs import manifest_entries, rtedit
from conftest import require

SHOTS = Path(__file__).resolve().parent / "_failures" / "batch_render"
"""Where the contact sheet's screenshot is kept for a person to look at."""


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    from rtedit.synth.library import write_library
    root = tmp_path_factory.mktemp("batch_render")
    write_library(root / "lib", 6, seed=2, cycles=1)
    (root / "lib" / "broken.bvh").write_text("HIERARCHY\nROOT Hips\n")
    proc = rtedit("batch", "render", root / "lib", "-o", root / "out", "--size", "240x160", "--workers", "2",
                  check=False)
    return root, proc


def test_one_preview_per_clip_and_an_index_that_links_them(rendered):
    root, proc = rendered
    out = root / "out"
    assert proc.returncode == 1 and "6 previews drawn, 1 failed" in proc.stdout
    assert proc.stderr.startswith(f"rtedit: error: {root / 'lib' / 'broken.bvh'}:3:1: ")
    previews = sorted(p.relative_to(out).as_posix() for p in out.rglob("*.png"))
    clips = sorted(p.relative_to(root / "lib").with_suffix(".png").as_posix()
                   for p in (root / "lib").rglob("*.bvh") if p.name != "broken.bvh")
    assert previews == clips
    page = (out / "index.html").read_text()
    assert sorted(re.findall(r'<img src="([^"]+)"', page)) == clips
    assert "broken.bvh" in page and "7 clips, 1 failed" in page
    from PIL import Image
    for rel in previews:
        img = np.asarray(Image.open(out / rel).convert("RGB"))
        assert img.shape == (160, 240, 3)
        assert (img.max(axis=-1) > 150).sum() > 200, f"{rel}: no figure drawn"  # the light bones on the dark floor
    assert manifest_entries(out)["broken.bvh"]["status"] == "failed"


def test_the_contact_sheet_shows_height_and_speed_in_metres(rendered):
    root, _ = rendered
    page = (root / "out" / "index.html").read_text()
    done = [e for e in manifest_entries(root / "out").values() if e["status"] == "done"]
    assert len(done) == 6
    for e in done:
        assert 1.1 < e.get("height_m", 0) < 2.1 and 0.3 < e["root_speed_m_s"] < 8, e
        assert (f"<dt>height m</dt><dd>{e['height_m']:.2f}</dd>" in page
                and f"<dt>speed m/s</dt><dd>{e['root_speed_m_s']:.2f}</dd>" in page), e["clip"]


def test_the_contact_sheet_loads_in_chromium_with_every_preview_shown(rendered):
    require(shutil.which("chromium") is not None, f"{CHROMIUM} is not installed (apt-get install chromium)")
    root, _ = rendered
    SHOTS.mkdir(parents=True, exist_ok=True)
    report = check_page(root / "out" / "index.html", SHOTS / "index.png")
    assert report.errors == []
    assert len(report.images) == 6
    assert all(complete and width == 240 for _, complete, width in report.images), report.images
    assert report.title == "rtedit previews (7 clips)"
    from PIL import Image
    shot = np.asarray(Image.open(SHOTS / "index.png").convert("RGB"))
    assert shot.shape == (900, 1200, 3) and shot.std() > 10


def test_the_checker_sees_a_broken_page(tmp_path):
    require(shutil.which("chromium") is not None, f"{CHROMIUM} is not installed (apt-get install chromium)")
    (tmp_path / "p.html").write_text('<!DOCTYPE html><html><head><title>t</title></head><body><img src="gone.png">'
                                     '<script>console.error("boom"); missing();</script></body></html>')
    report = check_page(tmp_path / "p.html", tmp_path / "p.png")
    assert report.images == [("gone.png", True, 0)]
    assert sorted(e.split(":")[0] for e in report.errors) == ["console.error", "exception", "log"]


def test_a_rerun_skips_the_previews_drawn_and_force_redraws_them(rendered):
    root, _ = rendered
    out = root / "out"
    before = {p: p.stat().st_mtime_ns for p in out.rglob("*.png")}
    proc = rtedit("batch", "render", root / "lib", "-o", out, "--size", "240x160", "--workers", "1", check=False)
    assert "0 previews drawn, 1 failed, 6 unchanged" in proc.stdout  # the broken clip is tried again
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*.png")} == before
    proc = rtedit("batch", "render", root / "lib", "-o", out, "--size", "240x160", "--workers", "1", "--force",
                  check=False)
    assert "6 previews drawn, 1 failed, 0 unchanged" in proc.stdout
    assert all(p.stat().st_mtime_ns != t for p, t in before.items())
