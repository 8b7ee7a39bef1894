"""What the renderer makes on the GPU, kept and released with its layer, with a real headless context.

The objects are watched through Python's profiler as moderngl hands them
out: nothing in the renderer or in moderngl is replaced.
"""

from __future__ import annotations

import sys
from collections import Counter
from contextlib import contextmanager

import numpy as np

from rtedit.decompose import MotionICA
from rtedit.render.compose import FrameRenderer, View
from rtedit.render.renderer import SPLAT_ABOVE
from rtedit.render.tracks import MeshTrack, ModelTrack, PointsTrack
from rtedit.render.views import motions_view
from rtedit.synth import generate
from rtedit.synth.explosion import explosion

SIZE = (192, 108)


@contextmanager
def gpu_objects_made():
    """Every buffer, vertex array, texture, framebuffer, renderbuffer and program moderngl makes in the block.

    Yields
    ------
    dict
        ``id(object) -> object``, filled as the block runs (the objects are
        held, so an id stays unique).
    """
    import moderngl
    makers = {getattr(moderngl.Context, name).__code__
              for name in ("buffer", "vertex_array", "simple_vertex_array", "texture", "framebuffer", "renderbuffer",
                           "depth_renderbuffer", "program", "compute_shader")}
    made: dict = {}

    def watch(frame, event, arg):
        if event == "return" and frame.f_code in makers and arg is not None:
            made[id(arg)] = arg

    sys.setprofile(watch)
    try:
        yield made
    finally:
        sys.setprofile(None)


def released(obj) -> bool:
    import moderngl
    return isinstance(obj.mglo, moderngl.InvalidObject)


def _dome_track(gl, n: int = 8) -> MeshTrack:
    """A small hemisphere mesh deformed by one component."""
    u, v = np.meshgrid(np.linspace(0, np.pi / 2, n), np.linspace(0, 2 * np.pi, 2 * n, endpoint=False), indexing="ij")
    pts = np.stack([np.sin(u) * np.cos(v), np.cos(u), np.sin(u) * np.sin(v)], -1).reshape(-1, 3)
    cols = 2 * n
    tris = [t for i in range(n - 1) for j in range(cols)
            for t in ((i * cols + j, i * cols + (j + 1) % cols, (i + 1) * cols + j),
                      (i * cols + (j + 1) % cols, (i + 1) * cols + (j + 1) % cols, (i + 1) * cols + j))]
    sources = np.sin(np.linspace(0, 6, 20))[:, None]
    return MeshTrack(gl, pts, pts[:, :, None] * 0.2, sources, np.array(tris))


def _every_kind_of_layer(gl, large_cloud_model) -> list[View]:
    """One view with a skeleton, a small cloud, a large (splatted) cloud and a mesh, on the ground."""
    walk = motions_view(gl, [generate("walk", cycles=1)], SIZE)[0]
    small = PointsTrack(gl, explosion(300, frames=20), label="small cloud")
    large = ModelTrack(gl, large_cloud_model)
    return [View(walk.tracks + [small, large, _dome_track(gl)], walk.camera, walk.viewport)]


def _large_cloud_model():
    return MotionICA(3, random_state=0).fit(explosion(SPLAT_ABOVE + 2_000, frames=24))  # 12 frames: too few to converge


def test_drawing_the_same_scene_again_makes_no_gpu_objects(gl):
    views = _every_kind_of_layer(gl, _large_cloud_model())
    fr = FrameRenderer(gl, SIZE, antialias="fxaa")
    fr.image(views, 0.0, labels=False)  # the first frame makes what the layers need
    with gpu_objects_made() as made:
        for t in np.linspace(0.05, 0.5, 6):
            fr.image(views, t, labels=False)
    kinds = Counter(type(o).__name__ for o in made.values())
    fr.release()
    assert sum(kinds.values()) == 0, f"made while drawing 6 more frames: {dict(kinds)}"


def test_forgetting_a_layer_releases_what_was_made_for_it(gl):
    model = _large_cloud_model()
    fr = FrameRenderer(gl, SIZE, antialias="none")
    fr.image(_every_kind_of_layer(gl, model), 0.0, labels=False)  # shared objects exist from here on
    views = _every_kind_of_layer(gl, model)
    with gpu_objects_made() as made:
        fr.image(views, 0.1, labels=False)
        fr.image(views, 0.2, labels=False)
    for tr in views[0].tracks:
        fr.renderer.forget(tr.layer)
    alive = Counter(type(o).__name__ for o in made.values() if not released(o))
    fr.release()
    assert dict(alive) == {}


def test_a_frame_renderer_releases_everything_its_own_renderer_made(gl):
    views = _every_kind_of_layer(gl, _large_cloud_model())
    with gpu_objects_made() as made:
        fr = FrameRenderer(gl, SIZE, antialias="fxaa")
        fr.image(views, 0.0, labels=False)
        fr.release()
    alive = Counter(type(o).__name__ for o in made.values() if not released(o))
    assert dict(alive) == {}


def test_frame_count_ends_on_or_before_the_last_moment():
    from rtedit.render.encode import frame_count
    assert frame_count(0.0, 25) == 1 and frame_count(1.0, 30) == 31
    assert frame_count(0.29, 100) == 30 and frame_count(0.1 * 3, 10) == 4  # 28.999999999999996, 3.0000000000000004
    for duration, fps in [(1.02, 30.0), (59 / 120, 25.0), (2.5, 24.0), (10.0, 29.97)]:
        n = frame_count(duration, fps)
        assert (n - 1) / fps <= duration + 1e-9 < n / fps, (duration, fps, n)


def _others(folder, name):
    return sorted(p.name for p in folder.iterdir() if p.name != name)


def test_the_editor_export_writes_the_cli_video_and_cleans_up(tmp_path):
    import os
    import time

    import imageio.v3 as iio

    from rtedit.app.video_export import VideoExport
    from rtedit.render.encode import frame_count
    walk = generate("walk", cycles=1)
    out = tmp_path / "walk.mp4"
    export = VideoExport([walk], ["walk"], str(out))
    seen = set()
    while not export.done:
        export.step()
        seen.add(export.done_frames)
        time.sleep(0.01)
    assert export.error is None and export.progress == 1 and len(seen) > 2  # progress came frame by frame
    meta, frames = iio.immeta(out), iio.imread(out)
    assert meta["codec"] == "h264" and "yuv420p" in meta["pix_fmt"] and meta["fps"] == 30
    assert frames.shape == (frame_count(walk.duration, 30), 720, 1280, 3)
    umask = os.umask(0)
    os.umask(umask)
    assert os.stat(out).st_mode & 0o777 == 0o666 & ~umask and _others(tmp_path, out.name) == []


def test_a_cancelled_export_leaves_the_old_output_and_no_temporary_file(tmp_path):
    import time

    from rtedit.app.video_export import VideoExport
    out = tmp_path / "walk.gif"
    out.write_bytes(b"the old video")
    export = VideoExport([generate("walk", cycles=1)], ["walk"], str(out), force=True)
    while export.done_frames == 0:
        export.step()
        time.sleep(0.01)
    export.cancel()
    assert export.done and 0 < export.progress < 1
    assert out.read_bytes() == b"the old video" and _others(tmp_path, out.name) == []
