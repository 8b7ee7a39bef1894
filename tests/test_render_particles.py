"""Particles drawn as soft temperature-coloured sprites, their trails, and the component grid of an explosion,
with a real headless OpenGL context (EGL through Mesa's llvmpipe)."""

from __future__ import annotations

import numpy as np
import pytest

from golden_images import compare
from rtedit import pipeline
from rtedit.edit.settings import Decomposition, Settings
from rtedit.motion.point_motion import PointMotion
from rtedit.motion.temperature_ramp import GLOW, ramp_position, temperature_colours
from rtedit.render.camera import Camera
from rtedit.render.compose import FrameRenderer, View, arrange_in_lanes, frame_view
from rtedit.render.particle_layer import sprite_intensity
from rtedit.render.particle_tracks import ParticleModelTrack, ParticlePointsTrack, temperature_basis
from rtedit.render.renderer import BACKGROUND
from rtedit.render.views import component_grid, motions_view
from rtedit.synth.explosion import explosion

SIZE = (320, 180)
N = 4000
K5 = Settings(decomposition=Decomposition(5, seed=0))


@pytest.fixture()
def update(request):
    return request.config.getoption("--update-goldens")


@pytest.fixture(scope="module")
def cloud():
    return explosion(N, frames=120, seed=0)


@pytest.fixture(scope="module")
def model(cloud):
    return pipeline.decompose([cloud], K5).model


def _image(gl, views, frame: float, fps: float, size=SIZE) -> np.ndarray:
    fr = FrameRenderer(gl, size, antialias="msaa")
    try:
        return fr.image(views, frame / fps, labels=False)
    finally:
        fr.release()


def _plume(img: np.ndarray) -> np.ndarray:
    """Pixels the sprites lit: brighter than the ground and the sky by a margin, (h, w) bool."""
    return img.astype(int).max(axis=-1) > 120


def test_a_sprite_is_the_ramp_colour_blended_as_the_python_stops_say(gl):
    """One sprite each of a hot, a middling and a cold particle: the centre pixel is the background with the
    ramp's colour blended in (smoke composited over, fire's light added), as computed here from the stops."""
    temps = np.array([2000.0, 1000.0, 300.0])
    pos = np.zeros((2, 3, 3))
    pos[:, :, 0] = [-2.0, 0.0, 2.0]
    cloud = PointMotion(pos, 30.0, kind="particles", attributes={"temperature": np.tile(temps, (2, 1))})
    track = ParticlePointsTrack(gl, cloud, point_size=0.6)
    track.layer.cold, track.layer.hot = 300.0, 2000.0
    view = View([track], Camera((0.0, 0.0, 0.0), 8.0, 0.0, 0.0, 35.0), (0, 0) + SIZE, follow=False, ground=False)
    fr = FrameRenderer(gl, SIZE, antialias="none")
    img = fr.image([view], 0.0, labels=False).astype(float) / 255
    fr.release()
    centres = view.camera_now.project(track.positions_at(0), *SIZE).round().astype(int)
    a = sprite_intensity(3)
    s = ramp_position(temps, hot=2000.0, cold=300.0)
    rgba = temperature_colours(temps, hot=2000.0, cold=300.0).astype(float)
    glow = np.clip((s - GLOW[0]) / (GLOW[1] - GLOW[0]), 0, 1)
    glow = glow * glow * (3 - 2 * glow)  # GLSL smoothstep
    light = rgba[:, :3] * a * (rgba[:, 3:] + (1 - rgba[:, 3:]) * glow[:, None])
    expected = np.minimum(light + np.array(BACKGROUND) * (1 - rgba[:, 3:] * a), 1.0)
    windows = [img[y - 4: y + 5, x - 4: x + 5].reshape(-1, 3) for x, y in centres]
    got = np.array([w[np.argmax(w.sum(axis=1))] for w in windows])  # the sprite's centre: its brightest pixel
    np.testing.assert_allclose(got, expected, atol=3 / 255)
    assert got[0, 1] > got[1, 1] > got[2, 2] - 0.2  # hot is yellow-white, middling red-orange
    assert abs(got[2, 0] - got[2, 2]) < 0.05  # cold is grey


def test_golden_sprites_fire_then_smoke(gl, cloud, update):
    """The explosion as the CPU path draws it at frame 6 (a white-yellow fireball), 50 (a red cap and stem) and
    115 (a grey smoke cap), side by side."""
    views = motions_view(gl, [cloud], SIZE, follow=False)
    fire, red, smoke = (_image(gl, views, f, cloud.fps) for f in (6, 50, 115))
    compare("particle_sprites", np.concatenate([fire, red, smoke], axis=1), update)
    px = fire.reshape(-1, 3).astype(int)
    hot = px[np.argsort(px.sum(axis=1))[-50:]]  # the fireball's brightest pixels
    assert np.median(hot[:, 0]) > 240 and np.median(hot[:, 1]) > 200  # yellow to white
    px = red.reshape(-1, 3).astype(int)
    glowing = px[px[:, 0] > 150]  # not the grey dust
    assert glowing.shape[0] > 200 and np.median(glowing[:, 1]) < 110  # red-orange
    sky = smoke[: smoke.shape[0] // 2].astype(int)
    cap = sky[np.abs(sky - np.round(np.array(BACKGROUND) * 255)).max(axis=-1) > 25]
    assert cap.shape[0] > 300 and np.median(np.abs(cap[:, 0] - cap[:, 2])) < 30  # the cap is grey smoke by now


def test_the_gpu_path_draws_what_the_cpu_path_draws(gl, cloud, model):
    """The model with its residual (positions and temperature) on the GPU against the file on the CPU."""
    cpu = motions_view(gl, [cloud], SIZE, follow=False)
    track = ParticleModelTrack(gl, model, keep_residual=True)
    gpu = [View([track], cpu[0].camera, cpu[0].viewport, follow=False)]
    a, b = _image(gl, cpu, 30, cloud.fps), _image(gl, gpu, 30, cloud.fps)
    assert np.abs(a.astype(int) - b.astype(int)).mean() < 1.0


def test_the_temperature_fit_follows_the_recorded_one(model, cloud):
    basis = temperature_basis(model, (0, cloud.n_frames))
    fit = basis[:, 0] + model.sources_ @ basis[:, 1:].T
    t = cloud.attributes["temperature"].astype(float)
    r2 = 1 - ((fit - t) ** 2).sum() / ((t - t.mean()) ** 2).sum()
    assert r2 > 0.9
    with_t = pipeline.decompose([cloud], Settings(decomposition=Decomposition(5, seed=0,
                                                                               attributes=("temperature",)))).model
    exact = temperature_basis(with_t, (0, cloud.n_frames))
    mine = exact[:, 0] + with_t.sources_ @ exact[:, 1:].T
    decoded = with_t.data_.decode(with_t.reconstruction()).attributes["temperature"]
    np.testing.assert_allclose(mine, decoded, rtol=0, atol=1e-2)  # the model's own temperature columns


def test_unborn_and_dead_particles_are_not_drawn(gl):
    pos = np.zeros((10, 2, 3))
    pos[:, 1, 0] = 1.0
    alive = np.ones((10, 2), dtype=bool)
    alive[:5, 0] = False   # born at frame 5
    alive[7:, 1] = False   # gone after frame 6
    cloud = PointMotion(pos, 10.0, kind="particles", alive=alive,
                        attributes={"temperature": np.full((10, 2), 1500.0)})
    track = ParticlePointsTrack(gl, cloud, point_size=0.5)
    view = View([track], Camera((0.5, 0.0, 0.0), 5.0, 0.0, 0.0, 35.0), (0, 0) + SIZE, follow=False, ground=False)
    background = np.round(np.array(BACKGROUND) * 255)
    lit = {f: np.abs(_image(gl, [view], f, 10.0) - background).max(axis=-1) > 25 for f in (2, 5, 8)}
    centres = view.camera_now.project(pos[0], *SIZE).round().astype(int)
    seen = {f: [bool(m[y, x]) for x, y in centres] for f, m in lit.items()}
    assert seen == {2: [False, True], 5: [True, True], 8: [True, False]}


def test_the_component_grid_of_an_explosion_tells_its_components_apart(gl, model, update):
    """Each component motion in its own colours (its own temperature) and framing: no two cells alike."""
    views = component_grid(gl, model, (480, 270))
    img = _image(gl, views, 70, model.data_.fps, (480, 270))
    compare("particle_grid", img, update)
    cells = []
    for v in views:
        x, y, w, h = v.viewport
        cell = img[y + 20: y + h, x: x + w]  # below the title
        mask = _plume(cell)
        rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
        assert rows.size and (rows[-1] - rows[0]) > 0.3 * h, f"{v.title}: the plume is not framed"
        cells.append(cell.astype(int))
    diffs = [np.abs(a - b).mean() for i, a in enumerate(cells) for b in cells[i + 1:]]
    assert min(diffs) > 4.0, f"two cells look alike: mean difference {min(diffs):.2f}"  # before: 1.98


def test_golden_trails_of_the_original_and_the_edited_explosion(gl, cloud, model, update):
    """The paper's Fig. 12: trajectories and the plume's top, the original beside its height x1.5 about frame 0."""
    from rtedit.analysis.plume import component_features
    h = component_features(model)["best"]["height"]["component"] - 1
    weights = np.ones(5)
    weights[h] = 1.5
    original = ParticleModelTrack(gl, model, label="original")
    edited = ParticleModelTrack(gl, model, weights=weights, offsets=(1 - weights) * model.sources_[0], label="edited")
    arrange_in_lanes([original, edited])
    for tr in (original, edited):
        tr.layer.show_trails = True
    cam = frame_view([original, edited], (480, 270), follow=False, zoom=1.6)
    views = [View([original, edited], cam, (0, 0, 480, 270), follow=False)]
    img = _image(gl, views, 50, cloud.fps, (480, 270))
    compare("particle_trails", img, update)
    top_o, top_e = original.layer.trails.top, edited.layer.trails.top
    np.testing.assert_allclose(top_e[0], top_o[0], atol=1e-6)  # anchored: the first frame is the original's
    assert top_e[-1, 1] - top_e[0, 1] > 1.2 * (top_o[-1, 1] - top_o[0, 1])  # the top rises further
    top_height = np.percentile(cloud.positions[-1, :, 1], 99)
    assert abs(top_o[-1, 1] - top_height) < 0.1 * top_height  # the top is the plume's top
    green = (img[..., 1].astype(int) > 180) & (img[..., 0].astype(int) < 150)
    assert green.sum() > 50  # the top's path drawn


def test_large_clouds_splatted_by_a_compute_pass_look_as_the_point_sprites_do(gl, cloud, monkeypatch):
    """The compute path (from SPLAT_ABOVE particles) against the point sprites, on sprites of about a pixel:
    the same light in the same places (order-independent sums against blending in order)."""
    import rtedit.render.particle_layer as particle_layer
    size = (480, 270)
    track = ParticlePointsTrack(gl, cloud, point_size=0.12)
    cam = Camera((0.0, 8.0, 0.0), 45.0, 30.0, 10.0, 35.0)
    views = [View([track], cam, (0, 0) + size, follow=False, ground=False)]
    points = _image(gl, views, 40, cloud.fps, size).astype(float)
    monkeypatch.setattr(particle_layer, "SPLAT_ABOVE", 0)
    assert track.layer.splatted
    splat = _image(gl, views, 40, cloud.fps, size).astype(float)
    again = _image(gl, views, 40, cloud.fps, size).astype(float)
    assert np.abs(again - splat).max() <= 1  # the sums start from zero every frame
    background = np.array(BACKGROUND) * 255
    # Light added, in blocks of 6 x 6 pixels (a splat is 2 x 2 pixels, a point sprite at least 2.26 across).
    added_p, added_s = ((img - background).clip(0).reshape(45, 6, 80, 6, 3).sum(axis=(1, 3)) for img in
                        (points, splat))
    lit_p, lit_s = (a.max(axis=-1) > 60 for a in (added_p, added_s))
    assert lit_p.sum() > 100 and (lit_p & lit_s).sum() > 0.9 * lit_p.sum()  # the same places
    np.testing.assert_allclose(added_s.sum(axis=(0, 1)), added_p.sum(axis=(0, 1)), rtol=0.2)  # as much light


def test_splatted_clouds_of_one_view_composite_together_where_they_are(gl, cloud, monkeypatch):
    """Two splatted clouds side by side in one view (the editor's original and result) share one composite,
    drawn over the rectangle the splat wrote only: both are drawn, as bright as each alone, in either order,
    and the sky beside them is left as it is."""
    import rtedit.render.particle_layer as particle_layer
    monkeypatch.setattr(particle_layer, "SPLAT_ABOVE", 0)
    size = (480, 270)
    left, right = (ParticlePointsTrack(gl, cloud, point_size=0.12) for _ in range(2))
    left.place((-9.0, 0.0, 0.0))
    right.place((9.0, 0.0, 0.0))
    cam = Camera((0.0, 8.0, 0.0), 60.0, 0.0, 10.0, 35.0)

    def image(tracks):
        return _image(gl, [View(tracks, cam, (0, 0) + size, follow=False, ground=False)], 40, cloud.fps,
                      size).astype(int)

    both, swapped, alone_left, alone_right = (image(t) for t in ([left, right], [right, left], [left], [right]))
    half, sky = size[0] // 2, np.round(np.array(BACKGROUND) * 255)

    def light(img):
        return (img - sky).clip(0).sum()

    assert light(alone_left[:, :half]) > 20 * light(alone_left[:, half:])  # the lanes apart
    for img in (both, swapped):
        np.testing.assert_allclose(light(img[:, :half]), light(alone_left[:, :half]), rtol=0.05)
        np.testing.assert_allclose(light(img[:, half:]), light(alone_right[:, half:]), rtol=0.05)
    assert np.abs(both - swapped).max() <= 1  # order-independent
    assert np.abs(both[:20] - sky).max() <= 1 and np.abs(both[:, :20] - sky).max() <= 1  # the sky as it was
