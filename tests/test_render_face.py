"""Faces drawn live: the mesh from a marker model on the GPU against the CPU, its closed parts, the heat map.

The built-in neutral and sad takes (2 s each, one blink in each) joined and decomposed into 6
components drive the built-in face (:class:`FaceRig.default`).
"""

from __future__ import annotations

import numpy as np
import pytest
from golden_images import compare

from rtedit.render.face_mesh import CAVITY, EYE, SKIN, classify_openings, eyeball, face_geometry
from rtedit.render.renderer import BACKGROUND, Renderer

K = 6


@pytest.fixture(scope="module")
def rig():
    from rtedit.face import FaceRig
    return FaceRig.default()


@pytest.fixture(scope="module")
def takes():
    from rtedit.synth.face import face_take
    return {e: face_take(e, duration=2.0) for e in ("neutral", "sad")}


@pytest.fixture(scope="module")
def model(takes):
    from rtedit.decompose import MotionICA
    from rtedit.decompose.marker_takes import join_takes
    return MotionICA(K, random_state=0).fit(join_takes([t.markers for t in takes.values()]))


@pytest.fixture()
def update(request):
    return request.config.getoption("--update-goldens")


def _component(model, takes, kind: str) -> int:
    """The component that best follows a known source of the joined takes (``speech`` is the jaw)."""
    s = np.concatenate([t.sources[kind][:, 0] for t in takes.values()])
    u = model.sources_ - model.sources_.mean(axis=0)
    s = s - s.mean()
    return int(np.argmax(np.abs(s @ u) / (np.linalg.norm(u, axis=0) * np.linalg.norm(s))))


def _open_frame(takes) -> int:
    return int(np.argmax(takes["sad"].sources["speech"][:, 0]))  # the jaw at its widest


def _image(gl, views, size, t):
    from rtedit.render.compose import FrameRenderer
    fr = FrameRenderer(gl, size, antialias="msaa")
    img = fr.image(views, t, labels=False)
    fr.release()
    return img


def _foreground(img: np.ndarray) -> np.ndarray:
    bg = np.array([round(c * 255) for c in BACKGROUND])
    return np.abs(img.astype(int) - bg).max(axis=-1) > 6


# --------------------------------------------------------------------------- the geometry (no GL)

def test_the_parts_close_the_head_and_face_outwards(rig):
    g = face_geometry(rig)
    counts = np.bincount(g.material, minlength=4)
    assert counts[SKIN] == rig.n_vertices and counts[CAVITY] > 0 and counts[EYE] > 0
    assert g.closed  # every edge walked once each way, copies of a rim vertex taken as the vertex
    v = g.extend(rig.vertices)
    n = g.normals(v)
    for mat in (SKIN, EYE):  # outwards: the skin on average forwards, each eyeball's normals from its centre
        idx = np.flatnonzero(g.material == mat)
        if mat == SKIN:
            assert n[idx].mean(axis=0) @ g.forward > 0.2
        else:
            for side in (idx[v[idx, 0] < 0], idx[v[idx, 0] > 0]):
                centre = v[side].mean(axis=0)
                assert np.all(np.einsum("ij,ij->i", n[side], v[side] - centre) > 0)
    np.testing.assert_allclose(g.forward, [0.0, 0.0, 1.0], atol=1e-9)  # the built-in face looks along +Z


def test_the_coarse_level_is_closed_over_the_same_vertices_and_draws_a_small_face_as_the_full_mesh(gl, model,
                                                                                                   takes, rig):
    from rtedit.render import face_layer
    from rtedit.render.face_mesh import _closed
    from rtedit.render.face_views import face_view
    g = face_geometry(rig)
    assert len(g.coarse) < 0.4 * len(g.triangles)
    assert _closed(g.coarse, g.extra, g.offset, rig.vertices)[0]  # no crack where the parts meet the skin
    assert np.isin(g.coarse, g.triangles).all()  # a subset of the vertices: the same deformed buffer
    size = (150, 188)  # a cell of the editor's main view (below COARSE_BELOW)
    views = face_view(gl, model, size, take=1)
    t = _open_frame(takes) / views[0].tracks[0].fps
    coarse = _image(gl, views, size, t)
    below, face_layer.COARSE_BELOW = face_layer.COARSE_BELOW, 0
    try:
        full = _image(gl, views, size, t)
    finally:
        face_layer.COARSE_BELOW = below
    diff = np.abs(coarse.astype(int) - full.astype(int)).max(axis=-1)
    assert diff.mean() < 2.0 and (diff > 40).mean() < 0.01, (diff.mean(), (diff > 40).mean())


def test_teeth_sit_behind_the_lips_the_upper_row_still_the_lower_dropping_with_the_jaw(rig):
    from rtedit.face import load_default_face
    from rtedit.render.face_mesh import TEETH
    g = face_geometry(rig)
    teeth = np.flatnonzero(g.material == TEETH)
    upper, lower = teeth[g.aux[teeth, 2] == 0], teeth[g.aux[teeth, 2] == 1]
    assert len(upper) == len(lower) > 0
    mouth, _ = classify_openings(rig.vertices, rig.openings)
    rim = rig.vertices[mouth]
    rest = g.extend(rig.vertices)
    assert (rest[teeth] @ g.forward < (rim @ g.forward).max() - 0.3).all()  # behind the lips' rim, by 3 mm
    assert (np.abs(rest[teeth, 0]) < 0.5 * np.ptp(rim[:, 0])).all()  # inside the mouth's corners
    assert rest[upper, 1].min() < rest[lower, 1].max()  # at rest the rows overlap, the lower behind
    face = load_default_face()
    opened = g.extend(face.deform({"jawOpen": 1.0}))
    lower_rim = [i for i in mouth if rig.vertices[i, 1] < rim[[np.argmin(rim[:, 0]), np.argmax(rim[:, 0])], 1].mean()]
    drop = (face.deform({"jawOpen": 1.0}) - rig.vertices)[lower_rim].mean(axis=0)
    np.testing.assert_allclose(opened[upper], rest[upper], atol=1e-12)  # fixed in the head's frame
    np.testing.assert_allclose(opened[lower] - rest[lower], np.broadcast_to(drop, (len(lower), 3)), atol=1e-9)
    assert drop[1] < -1.5  # cm: the jaw opens, the lower row drops with it


def test_the_open_mouth_shows_both_rows_of_teeth_and_the_closed_mouth_none(gl, model, takes):
    from rtedit.render.camera import Camera
    from rtedit.render.compose import View
    from rtedit.render.face_layer import FaceModelTrack
    size = (200, 150)
    track = FaceModelTrack(gl, model, take=1)
    names = track.rig.marker_names
    lips = [names.index(n) for n in ("UpperLipInner_C", "LowerLipInner_C")]
    counts = {}
    for frame in (_open_frame(takes), 0):
        markers = track.positions_at(frame)
        mouth = markers[lips].mean(axis=0)
        cam = Camera(tuple(mouth), 12.0, 0.0, 0.0)
        img = _image(gl, [View([track], cam, (0, 0) + size, follow=False, ground=False)], size,
                     frame / track.fps).astype(int)
        r, gr, b = img[..., 0], img[..., 1], img[..., 2]
        ivory = (r > 120) & (np.abs(r - gr) < 20) & (r - b < 45)
        (x0, y_up), (_, y_low) = np.round(cam.project(markers[lips], *size)).astype(int)
        counts[frame] = (int(ivory[:y_up + (y_low - y_up) // 2].sum()), int(ivory[y_up + (y_low - y_up) // 2:].sum()))
    above, below = counts[_open_frame(takes)]
    assert above > 20 and below > 20, counts  # the upper row under the upper lip, the lower above the lower lip
    assert sum(counts[0]) < 5, counts  # lips together: none


def test_eyeballs_sit_behind_the_lids_and_follow_the_head_not_the_lids(rig):
    from rtedit.face import load_default_face
    g = face_geometry(rig)
    _, eyes = classify_openings(rig.vertices, rig.openings)
    assert len(eyes) == 2
    face = load_default_face()
    for loop in eyes:
        centre, radius = eyeball(rig.vertices, loop, g.forward)
        assert 0.9 < radius < 1.3  # cm: an eyeball (the opening is 2.4 cm wide)
        side = "L" if centre[0] > 0 else "R"
        for shape in (None, f"eyeBlink_{side}", f"eyeWide_{side}", f"eyeSquint_{side}"):
            skin = rig.vertices if shape is None else face.deform({shape: 1.0})
            assert np.linalg.norm(skin - centre, axis=1).min() > radius  # no skin inside the eye, lids shut or wide
    # Moving the skin (a blink) moves the socket's rim with it and leaves the eyeballs where they are.
    closed_lids = g.extend(face.deform({"eyeBlink_L": 1.0, "eyeBlink_R": 1.0}))
    rest = g.extend(rig.vertices)
    eye = g.material == EYE
    np.testing.assert_array_equal(closed_lids[eye], rest[eye])
    socket = (g.material == CAVITY) & (rest[:, 1] > 1.0)
    assert np.abs(closed_lids[socket] - rest[socket]).max() > 0.2


def test_the_mouth_cavity_opens_with_the_lips_and_the_bases_extend_linearly(rig):
    from rtedit.face import load_default_face
    g = face_geometry(rig)
    face = load_default_face()
    mouth = (g.material == CAVITY) & (g.extend(rig.vertices)[:, 1] < 0)
    closed, opened = g.extend(rig.vertices), g.extend(face.deform({"jawOpen": 0.6}))
    assert np.ptp(opened[mouth, 1]) > np.ptp(closed[mouth, 1]) + 0.5  # the pocket opens with the jaw
    rng = np.random.default_rng(1)
    basis, c = rng.normal(size=(rig.n_vertices, 3, 4)), rng.normal(size=4)
    np.testing.assert_allclose(g.extend(rig.vertices + basis @ c), g.extend(rig.vertices) + g.extend_basis(basis) @ c,
                               atol=1e-9)


# --------------------------------------------------------------------------- GPU against CPU

def test_gpu_mesh_and_normals_equal_the_cpu(gl, model):
    from rtedit.render.face_layer import FaceModelTrack, read_back
    rng = np.random.default_rng(0)
    renderer = Renderer(gl)
    gpu = FaceModelTrack(gl, model, take=1, weights=rng.uniform(0, 2, K), offsets=rng.normal(size=K))
    cpu = FaceModelTrack(gl, model, take=1, weights=gpu.weights, offsets=gpu.offsets, gpu=False)
    size = gpu.geometry.size
    for t in (0.0, 17.5, 100.0):
        gpu.set_frame(t)
        cpu.set_frame(t)
        p, n = read_back(renderer, gpu.layer)
        want_p, want_n = gpu.mesh_at(t), gpu.normals_at(t)
        assert np.abs(p - want_p).max() <= 1e-5 * size
        err = np.linalg.norm(n - want_n, axis=1)
        assert err.max() < 1e-3 and np.median(err) < 1e-5  # float32 cross products of millimetre triangles
        # The CPU path (the fallback) uploads what matches the GPU to 1e-5 of the face's size.
        p_cpu, n_cpu = read_back(renderer, cpu.layer)
        assert np.abs(p_cpu - p).max() <= 1e-5 * size
        assert np.linalg.norm(n_cpu - n, axis=1).max() < 1e-3
    renderer.release()


def test_the_mesh_carries_the_reconstructed_markers_and_the_head_motion(gl, model, takes, rig):
    from rtedit.render.face_layer import FaceMarkerTrack, FaceModelTrack, read_back
    renderer = Renderer(gl)
    fd = model.data_
    start, _ = fd.frame_ranges[1]
    head = fd.takes[1].head
    track = FaceModelTrack(gl, model, take=1)
    for t in (0, 40, 90):
        track.set_frame(t)
        p, _ = read_back(renderer, track.layer)
        markers = model.reconstruction()[start + t].reshape(-1, 3) @ head.rotations[t].T + head.translations[t]
        np.testing.assert_allclose(p[track.geometry.marker_vertices], markers, atol=1e-4)  # W is exact at markers
    # A marker file: the head's motion taken off against the rest markers and put back as the transform.
    sad = takes["sad"].markers
    files = FaceMarkerTrack(gl, sad, rig)
    files.set_frame(30)
    p, n = read_back(renderer, files.layer)
    np.testing.assert_allclose(p[files.geometry.marker_vertices], sad.positions[30], atol=1e-4)
    assert np.abs(p - files.mesh_at(30)).max() <= 1e-5 * files.geometry.size
    assert np.linalg.norm(n - files.normals_at(30), axis=1).max() < 1e-3
    truth = takes["sad"].head[30]
    assert np.abs(files.head_at(30)[:3, :3] - truth[:3, :3]).max() < 0.02  # the fitted head turn, noise aside
    renderer.release()


def test_a_weight_change_uploads_only_the_coefficients(gl, model):
    from rtedit.render.face_layer import FaceModelTrack
    track = FaceModelTrack(gl, model, take=0)
    basis = track.layer.recon.basis.read()
    track.weights[2] = 0.0
    track.set_frame(10)
    assert track.layer.recon.basis.read() == basis
    assert track.layer.recon.coeffs[2] == 0.0


def test_no_view_shows_through_the_head(gl, model, takes):
    """From every side at the widest jaw opening the head is whole: no hole in its silhouette, the open
    mouth dark (the cavity, not the inside of the back of the head), the eyes white and iris (not skin)."""
    from scipy.ndimage import binary_fill_holes

    from rtedit.render import face_layer
    from rtedit.render.camera import Camera
    from rtedit.render.compose import View
    from rtedit.render.face_layer import FaceModelTrack
    track = FaceModelTrack(gl, model, take=1)
    frame = _open_frame(takes)
    names = track.rig.marker_names
    markers = track.positions_at(frame)
    mouth = markers[[names.index(n) for n in ("UpperLipInner_C", "LowerLipInner_C")]].mean(axis=0)
    # A hole stays enclosed at four times the size; a gap behind an ear that closes into an enclosed pixel
    # at 160x120 opens. The coarse level (small views) as well as the full mesh.
    below = face_layer.COARSE_BELOW
    try:
        for level, face_layer.COARSE_BELOW in (("full mesh", 0), ("coarse level", 10 ** 6)):
            for yaw, pitch in ((0, 0), (0, -30), (35, 10), (-60, -15), (180, 0), (90, 0), (20, -80)):
                for size in ((160, 120), (640, 480)):
                    view = View([track], Camera(tuple(mouth), 45.0, yaw, pitch), (0, 0) + size, follow=False,
                                ground=False)
                    mask = _foreground(_image(gl, [view], size, frame / track.fps))
                    if (binary_fill_holes(mask) == mask).all():
                        break
                else:
                    raise AssertionError(f"a hole in the head seen from yaw {yaw}, pitch {pitch} ({level})")
    finally:
        face_layer.COARSE_BELOW = below
    size = (160, 120)
    for yaw, pitch in ((0, 0), (25, -20), (-30, 15)):
        cam = Camera(tuple(mouth), 6.0, yaw, pitch)
        img = _image(gl, [View([track], cam, (0, 0) + size, follow=False, ground=False)], size, frame / track.fps)
        x, y = np.round(cam.project(mouth[None], *size)[0]).astype(int)
        r, gr, b = img[y - 1:y + 2, x - 1:x + 2].reshape(-1, 3).mean(axis=0)
        teeth = abs(r - gr) < 25 and r - b < 45 and r > 90  # ivory: no skin's red
        assert (r + gr + b) / 3 < 50 or teeth, f"the mouth is neither dark nor teeth from yaw {yaw}, pitch {pitch}"
    g = track.geometry
    eyes = [g.material == EYE]
    img = _image(gl, [View([track], Camera(tuple(markers.mean(axis=0)), 40.0, 0.0, 0.0), (0, 0) + size,
                           follow=False, ground=False)], size, frame / track.fps)
    cam = Camera(tuple(markers.mean(axis=0)), 40.0, 0.0, 0.0)
    mesh = track.mesh_at(frame)
    for side in (mesh[:, 0] < 0, mesh[:, 0] > 0):
        eye = eyes[0] & side
        front = mesh[eye][np.argmax(mesh[eye] @ g.forward)]  # the pupil
        x, y = np.round(cam.project(front[None], *size)[0]).astype(int)
        r, gr, _ = img[y, x].astype(int)
        assert not (r > gr + 30 and r > 120), f"skin where the eye is: {img[y, x]}"


def test_the_heat_map_paints_where_a_component_acts_and_markers_show_on_the_skin(gl, model, takes):
    from rtedit.render.face_views import face_view
    size = (200, 200)
    blink, jaw = _component(model, takes, "blink"), _component(model, takes, "speech")
    views = face_view(gl, model, size, take=1, camera={"yaw": 0.0, "pitch": 0.0})
    track = views[0].tracks[0]
    names = track.rig.marker_names
    cam = views[0].camera
    t = 20
    marker_px = np.round(cam.project(track.positions_at(t), *size)).astype(int)

    def heat_near(img, which):  # the heat ramp's lightness about the named markers
        px = marker_px[[names.index(n) for n in names if which(n)]]
        return np.mean([img[y - 1:y + 2, x - 1:x + 2].mean() for x, y in px])

    lids = lambda n: "Lid" in n and "Crease" not in n
    lips = lambda n: "Lip" in n
    shown = {}
    for name, component in (("blink", blink), ("jaw", jaw)):
        track.show_influence(component)
        shown[name] = _image(gl, views, size, t / track.fps).astype(float)
    # What is painted: |G_i| over its largest at a marker. The blink component moves the lids, the jaw's hardly.
    lid_vertices = track.geometry.marker_vertices[[names.index(n) for n in names if lids(n)]]
    lip_vertices = track.geometry.marker_vertices[[names.index(n) for n in names if lips(n)]]
    assert track.influence(blink)[lid_vertices].mean() > 0.4
    assert track.influence(jaw)[lid_vertices].mean() < 0.05
    assert track.influence(jaw)[lip_vertices].mean() > 0.4
    # And it is painted: lighter where the influence is (the markers' pixels; lid markers sit on the eyes' rims).
    assert heat_near(shown["blink"], lids) > heat_near(shown["jaw"], lids) + 12
    assert heat_near(shown["jaw"], lips) > heat_near(shown["jaw"], lids) + 25
    # Markers on: marker-coloured dots at the markers; off: none.
    track.show_influence(None)
    track.layer.show_markers = True
    img = _image(gl, views, size, t / track.fps).astype(int)
    dots = (img[..., 2] > 170) & (img[..., 0] < 120)
    seen = [dots[max(y - 2, 0):y + 3, max(x - 2, 0):x + 3].any() for x, y in marker_px]
    assert np.mean(seen) > 0.8 and dots.sum() > 100
    track.layer.show_markers = False
    img = _image(gl, views, size, t / track.fps).astype(int)
    assert not ((img[..., 2] > 170) & (img[..., 0] < 120)).any()


def test_forgetting_a_face_releases_what_was_made_for_it(gl, model):
    from test_render_resources import gpu_objects_made, released

    from rtedit.render.compose import FrameRenderer
    from rtedit.render.face_views import face_view
    renderer = Renderer(gl)
    fr = FrameRenderer(gl, (64, 48), renderer)
    views = face_view(gl, model, (64, 48), take=0, markers=True)
    fr.draw(views, 0.0)  # compile the programs first: they belong to the renderer, not the layer
    renderer.forget(views[0].tracks[0].layer)
    with gpu_objects_made() as made:
        fr.draw(views, 0.1)
    layer_objects = [o for o in made.values() if "Program" not in type(o).__name__ and "Compute" not in type(o).__name__]
    assert layer_objects
    renderer.forget(views[0].tracks[0].layer)
    assert all(released(o) for o in layer_objects)
    fr.release()
    renderer.release()


# --------------------------------------------------------------------------- golden images

def test_golden_face_view(gl, model, takes, update):
    from rtedit.render.face_views import face_view
    size = (320, 240)
    views = face_view(gl, model, size, take=1)
    compare("face_view", _image(gl, views, size, _open_frame(takes) / views[0].tracks[0].fps), update)


def test_golden_face_heat_map(gl, model, takes, update):
    from rtedit.render.face_views import face_view
    size = (320, 240)
    views = face_view(gl, model, size, take=1, heat=_component(model, takes, "speech"), markers=True)
    compare("face_heat_map", _image(gl, views, size, 20 / views[0].tracks[0].fps), update)


def test_golden_face_grid(gl, model, takes, update):
    from rtedit.render.face_views import face_grid
    size = (480, 270)
    views = face_grid(gl, model, size, take=1)
    compare("face_grid", _image(gl, views, size, _open_frame(takes) / views[0].tracks[0].fps), update)


def test_a_face_drawn_twice_shares_one_mesh_with_its_own_heat_map(gl, model):
    from rtedit.render.compose import View
    from rtedit.render.face_layer import FaceModelTrack, read_back
    from rtedit.render.face_views import face_camera
    renderer = Renderer(gl)
    track = FaceModelTrack(gl, model, take=1)
    again = track.alias()
    again.show_influence(0)
    track.set_frame(33)
    np.testing.assert_array_equal(read_back(renderer, again.layer)[0], read_back(renderer, track.layer)[0])
    size = (120, 90)
    cam = face_camera([track], size, None)
    plain = _image(gl, [View([track], cam, (0, 0) + size, follow=False, ground=False)], size, 33 / track.fps)
    heat = _image(gl, [View([again], cam, (0, 0) + size, follow=False, ground=False)], size, 33 / track.fps)
    assert np.abs(plain.astype(int) - heat.astype(int)).max(axis=-1).mean() > 20  # the heat on the alias only
    assert track.layer.heat is None
    renderer.forget(again.layer)
    renderer.forget(track.layer)
    renderer.release()
