"""Characters in lanes (issue 11, item 3): A, B and the result never overlap, on any frame,
in ``rtedit render``'s view and in the editor's main view, for the demo and real clip pairs;
the editor's result stands in one lane whether the preview or the processed result is shown.

The check is geometric and independent of the renderer's own helpers: each
character's joints projected through the camera of the frame as drawn (by
the real FrameRenderer on the headless context), grown by the head's radius
at their distance, and each label's box where it is drawn.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from conftest import clip_path
from rtedit.app.scenes import EditorScenes
from rtedit.app.session import Session
from rtedit.decompose import MotionICA, join
from rtedit.edit.transfer import TransferSpec
from rtedit.io.bvh_reader import read_bvh
from rtedit.motion.kinematics import positions
from rtedit.render.compose import FrameRenderer, label_font, label_places
from rtedit.render.layers import PALETTE
from rtedit.render.renderer import Renderer
from rtedit.render.tracks import ModelTrack
from rtedit.render.views import motions_view

SIZE = (320, 180)
PAIRS = {"xia": ("xia/neutral_01_000.bvh", "xia/depressed_13_000.bvh"),
         "cmu": ("cmu/35_01.bvh", "cmu/139_33_first600.bvh")}
IMGUI_CHAR, IMGUI_LINE = 7.0, 17.0  # the editor's label font, about


def _session(name, mocap) -> Session:
    s = Session(autosave=False)
    if name == "demo":
        from rtedit.synth import generate
        s.open_motions([generate("walk", cycles=3), generate("sneak", cycles=3)], ["walk", "sneak"])
    else:
        assert s.open_files([str(clip_path(mocap, p)) for p in PAIRS[name]]), s.errors
    s.wait(120)
    s.set_transfer(TransferSpec())
    s.wait(120)
    assert s.processed_is_current and not s.errors, s.errors
    return s


@pytest.fixture(scope="module")
def sessions(request):
    made = {}
    yield made
    for s in made.values():
        s.close()


def _body_box(track, cam, size):
    """Pixel box of a character as drawn: joints projected, grown by the head's radius at their depth."""
    p = track.positions_at(track.current)
    clip = np.concatenate([p, np.ones((len(p), 1))], axis=1) @ cam.view_projection(size[0] / size[1])
    ndc = clip[:, :2] / clip[:, 3:4]
    x, y = (ndc[:, 0] + 1) / 2 * size[0], (1 - ndc[:, 1]) / 2 * size[1]
    radius = 0.062 * track.layer.height * size[1] / (2 * np.tan(np.radians(cam.fov) / 2) * clip[:, 3])
    return (x - radius).min(), (y - radius).min(), (x + radius).max(), (y + radius).max()


def _overlap(a, b) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _check_every_frame(gl, view, widths, line_height, where):
    """Every frame of the clip, drawn: no two boxes (characters, labels) overlap; characters stay in view."""
    fr = FrameRenderer(gl, SIZE, antialias="none")
    first = view.tracks[0]
    try:
        for f in range(first.n_frames):
            fr.draw([view], f / first.fps)
            cam = view.camera_now
            bodies = [_body_box(tr, cam, SIZE) for tr in view.tracks]
            places = label_places(view, view.tracks, widths, line_height)
            labels = [(x, y, x + w, y + line_height) for (x, y), w in zip(places, widths)]
            boxes = bodies + labels
            n = len(bodies)
            for i in range(len(boxes)):
                for j in range(i + 1, len(boxes)):
                    if j == i + n:  # a character's own label sits on its head
                        continue
                    assert not _overlap(boxes[i], boxes[j]), \
                        f"{where}, frame {f}: box {i} {np.round(boxes[i])} overlaps box {j} {np.round(boxes[j])}"
            for i, (l, t, r, b) in enumerate(bodies):
                assert l > 0 and t > 0 and r < SIZE[0] and b < SIZE[1], f"{where}, frame {f}: character {i} leaves the view"
    finally:
        fr.release()


@pytest.mark.parametrize("name", ["demo", "xia", "cmu"])
def test_no_two_characters_or_labels_overlap_on_any_frame(gl, mocap, sessions, name):
    s = sessions.setdefault(name, _session(name, mocap))
    labels = [f"A: {s.names[0]}", f"B: {s.names[1]}", "result"]
    # rtedit render (and the editor's video export): A, B and the processed result in their lanes.
    views = motions_view(gl, s.motions[:2] + [s.results.processed], SIZE, labels=labels)
    assert [tuple(tr.layer.color) for tr in views[0].tracks] == [tuple(PALETTE[p]) for p in ("base", "style", "result")]
    font, line = label_font(SIZE[1])
    _check_every_frame(gl, views[0], [font.getlength(t) for t in labels], line, f"{name}, rtedit render")
    # The editor's main view, with the processed result and then with the live preview in its place.
    scenes = EditorScenes(gl, s, Renderer(gl))
    scenes.update(SIZE, (64, 64))
    scenes.frame(SIZE, 35.0, 12.0)
    shown = scenes.main_views(SIZE)[0]
    assert shown.tracks[2] is scenes.processed
    assert [tuple(tr.layer.color) for tr in shown.tracks] == [tuple(PALETTE[p]) for p in ("base", "style", "result")]
    widths = [IMGUI_CHAR * len(tr.layer.label) for tr in shown.tracks]
    _check_every_frame(gl, shown, widths, IMGUI_LINE, f"{name}, editor, processed")
    s.state = replace(s.state, weights=(0.5,) + s.state.weights[1:])  # a slider moving: the preview is shown
    scenes.update(SIZE, (64, 64))
    shown = scenes.main_views(SIZE)[0]
    assert shown.tracks[2] is scenes.preview
    widths = [IMGUI_CHAR * len(tr.layer.label) for tr in shown.tracks]
    _check_every_frame(gl, shown, widths, IMGUI_LINE, f"{name}, editor, preview")


@pytest.mark.parametrize("name", ["demo", "xia", "cmu"])
def test_the_preview_stands_where_the_processed_result_does(gl, mocap, sessions, name):
    """Same lane, same path, frame by frame: only the edit (not the placement) tells them apart."""
    s = sessions.setdefault(name, _session(name, mocap))
    scenes = EditorScenes(gl, s, Renderer(gl))
    scenes.update(SIZE, (64, 64))
    preview, processed = scenes.preview, scenes.processed
    np.testing.assert_allclose(preview.offset, processed.offset)
    a = scenes.inputs[0]
    height = np.ptp(a.positions_at(0)[:, 1])
    start = s.results.model.data_.clips[0].start  # frames before the prepared clip (a rest pose)
    for f in range(0, preview.n_frames, 7):
        gap = np.abs(preview.center_at(f) - processed.center_at(f + start))[[0, 2]].max()
        assert gap < 0.03 * height, f"{name}, frame {f}: the preview stands {gap / height:.2f} body heights away"
    # The result's lane follows A's path one lane over: the same shift at every frame.
    shift = processed.center_at(0) - a.center_at(0)
    for f in range(0, processed.n_frames, 11):
        np.testing.assert_allclose((processed.center_at(f) - a.center_at(f))[[0, 2]], shift[[0, 2]],
                                   atol=0.05 * height)


def test_a_turning_clip_previews_in_its_file_frame(gl, mocap):
    """Known answer: unedited, the GPU preview of a clip prepared frame by frame (it turns) is the file's motion."""
    a, b = (read_bvh(clip_path(mocap, p)) for p in ("cmu/139_33_first600.bvh", "cmu/35_01.bvh"))
    model = MotionICA(4, random_state=0).fit(join([a, b]))
    clip = model.data_.clips[0]
    assert clip.per_frame_facing and np.ptp(clip.turned_by) > 1.0  # it turns by more than a radian
    track = ModelTrack(gl, model, keep_residual=True, frames=model.data_.frame_ranges[0],
                       turn=(clip.turned_by, clip.motion.root_positions[0]))
    truth = positions(a)[:, a.skeleton.body_joints]
    renderer = Renderer(gl)
    for f in (0, 150, 333, 599):
        np.testing.assert_allclose(track.positions_at(f), truth[clip.start + f], atol=1e-9)
        track.set_frame(f)
        assert np.abs(renderer.capture(track.layer.recon) - truth[clip.start + f]).max() < 1e-4 * 30
    np.testing.assert_allclose(track.center_at(321.5), track.positions_at(321.5).mean(axis=0), atol=1e-9)
    renderer.release()
