"""rtedit -> USD -> rtedit for every kind, USD's own validation, the units field and the refusals."""

from __future__ import annotations

import importlib.util
import subprocess
import sys

import numpy as np
import pytest
from conftest import clip_path, require

from rtedit.io import load, save, stated_units
from rtedit.io.usd_files import save_usd_side_by_side
from rtedit.io.usd_mesh import write_mesh_usd
from rtedit.io.usd_stage import validation_errors
from rtedit.motion.kinematics import height, positions
from rtedit.motion.units import guess_units, meters_per_unit
from rtedit.synth import face_take, generate
from rtedit.synth.explosion import explosion

@pytest.fixture(autouse=True)
def _usd_core():
    require(importlib.util.find_spec("pxr") is not None, 'usd-core is not installed (pip install -e ".[usd]")')


def _stage(path):
    from pxr import Usd, UsdGeom
    stage = Usd.Stage.Open(str(path))
    return stage, UsdGeom


@pytest.mark.parametrize("suffix", [".usda", ".usdc", ".usd"])
def test_a_cmu_clip_comes_back_frame_for_frame(mocap, tmp_path, suffix):
    m = load(clip_path(mocap, "cmu/35_01.bvh"))[1:121]
    path = tmp_path / f"walk{suffix}"
    save(m, path)
    back = load(path)
    assert back.skeleton.names == m.skeleton.names and back.skeleton.end_sites == m.skeleton.end_sites
    assert back.n_frames == m.n_frames and back.fps == m.fps and back.units == m.units == "5.7 cm"
    err = np.abs(positions(back) - positions(m)).max(axis=(1, 2)) / height(m)
    assert err.max() < 1e-6, f"worst frame {err.argmax()}: {err.max():.3g} of the body height"
    assert validation_errors(path) == []
    stage, UsdGeom = _stage(path)
    assert UsdGeom.GetStageUpAxis(stage) == "Y" and UsdGeom.GetStageMetersPerUnit(stage) == pytest.approx(0.057)
    assert stage.GetTimeCodesPerSecond() == 120 and (stage.GetStartTimeCode(), stage.GetEndTimeCode()) == (0, 119)
    assert stage.GetDefaultPrim().GetPath() == "/Root"


def test_pxr_skinning_puts_the_joints_where_rtedit_puts_them(tmp_path):
    """USD's own kinematics (UsdSkel, in the world: the root's path rides on the Skeleton prim) of the
    written animation equals rtedit's forward kinematics."""
    from pxr import Usd, UsdGeom, UsdSkel
    m = generate("sneak", cycles=1)[:40]
    path = tmp_path / "sneak.usdc"
    save(m, path)
    stage = Usd.Stage.Open(str(path))
    query = UsdSkel.Cache().GetSkelQuery(UsdSkel.Skeleton(stage.GetPrimAtPath("/Root/Figure/Skeleton")))
    p = positions(m)
    for f in range(m.n_frames):
        usd = np.array(query.ComputeJointWorldTransforms(UsdGeom.XformCache(Usd.TimeCode(f))))[:, 3, :3]
        assert np.abs(usd - p[f]).max() < 1e-6 * height(m), f"frame {f}"
    capsules = stage.GetPrimAtPath("/Root/Figure/Capsules")
    assert capsules.IsValid() and UsdSkel.BindingAPI(capsules).GetSkeletonRel().GetTargets()


@pytest.mark.parametrize("moves", ["root", "joints", "nothing"])
def test_translations_are_sampled_where_they_change(tmp_path, moves):
    """The root's path alone (BVH) rides on the SkelRoot, one vector a frame; a joint below the root that
    translates samples every joint's translation; a figure standing still samples none. Each comes back,
    and UsdSkel's own world-space kinematics puts the joints where rtedit does."""
    import dataclasses

    from pxr import Usd, UsdGeom, UsdSkel
    m = generate("walk", cycles=1)[:30]
    tr = np.array(m.translations)
    if moves == "joints":
        tr[:, 1] += np.sin(np.arange(m.n_frames) / 5.0)[:, None] * 0.05 * height(m)
    elif moves == "nothing":
        tr[:] = tr[0]
    m = dataclasses.replace(m, translations=tr)
    path = tmp_path / f"{moves}.usdc"
    save_usd_side_by_side([m], path, names=["Figure"])  # placed at the origin: the SkelRoot's own translation
    back = load(path)
    assert np.abs(positions(back) - positions(m)).max() < 1e-6 * height(m)
    stage = Usd.Stage.Open(str(path))
    anim = UsdSkel.Animation(stage.GetPrimAtPath("/Root/Figure/Skeleton/Animation"))
    place = stage.GetPrimAtPath("/Root/Figure").GetAttribute("xformOp:translate")
    assert anim.GetTranslationsAttr().GetNumTimeSamples() == (m.n_frames if moves == "joints" else 0)
    assert (place.GetNumTimeSamples() if place else 0) == (m.n_frames if moves == "root" else 0)
    query = UsdSkel.Cache().GetSkelQuery(UsdSkel.Skeleton(stage.GetPrimAtPath("/Root/Figure/Skeleton")))
    p = positions(m)
    for f in range(m.n_frames):
        usd = np.array(query.ComputeJointWorldTransforms(UsdGeom.XformCache(Usd.TimeCode(f))))[:, 3, :3]
        assert np.abs(usd - p[f]).max() < 1e-6 * height(m), f"frame {f}"
    assert validation_errors(path) == []


def test_the_capsule_figure_has_the_renderers_sizes():
    """The USD figure's spheres and tubes have the radii the renderer draws (one place for them)."""
    from rtedit.motion.capsule_mesh import capsule_mesh, skeleton_topology, sphere
    from rtedit.motion.roles import rest_points
    from rtedit.render.layers import SkeletonLayer
    m = generate("sneak", cycles=1)[:2]
    sk, h = m.skeleton, 1.7
    joints, parents, sides, head = skeleton_topology(sk)
    bone, joint = SkeletonLayer(None, parents, sides, h, head=head).instance_data()
    points, _, bound = capsule_mesh(sk, h)
    rest, n_ball = rest_points(sk), len(sphere()[0])
    for k, j in enumerate(joints):
        ball = points[bound == j][:n_ball]  # a joint's sphere comes first among its points, its tubes after
        np.testing.assert_allclose(np.linalg.norm(ball - rest[j], axis=1), joint["radius"][k], rtol=1e-6)
    root = joints[parents[1]]
    tube = points[bound == root][n_ball:n_ball + 24]  # the first bone: 12 points at the parent, 12 at the child
    np.testing.assert_allclose(np.linalg.norm(tube[:12] - rest[root], axis=1), bone["radii"][0][0], rtol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(tube[12:] - rest[joints[1]], axis=1), bone["radii"][0][1], rtol=1e-6)


def test_particles_come_back_with_births_ids_and_temperature(tmp_path):
    p = explosion(1500, frames=30)
    assert p.alive is not None and not p.alive[0].all()  # some are born mid-sequence
    path = tmp_path / "boom.usdc"
    save(p, path)
    back = load(path)
    size = np.ptp(p.positions.reshape(-1, 3), axis=0).max()
    assert back.kind == "particles" and back.units == "m" and back.fps == p.fps
    assert np.array_equal(back.ids, p.ids) and np.array_equal(back.alive_mask, p.alive_mask)
    err = np.abs(back.positions - p.positions).max(axis=(1, 2)) / size
    assert err.max() < 1e-6, f"worst frame {err.argmax()}: {err.max():.3g} of the cloud's size"
    for name in p.attributes:
        assert np.abs(back.attributes[name] - p.attributes[name]).max() <= 1e-6 * np.abs(p.attributes[name]).max()
    assert validation_errors(path) == []
    stage, UsdGeom = _stage(path)
    cloud = UsdGeom.Points(stage.GetPrimAtPath("/Root/Particles"))
    assert len(cloud.GetPointsAttr().Get(0)) == int(p.alive_mask[0].sum())  # only the living
    from rtedit.motion.temperature_ramp import temperature_colours, temperature_range
    cold, hot = temperature_range(p.attributes["temperature"], p.alive_mask)
    for f in (0, 29):
        colours = np.array(UsdGeom.PrimvarsAPI(cloud).GetPrimvar("displayColor").ComputeFlattened(f))
        want = temperature_colours(p.attributes["temperature"][f][p.alive_mask[f]], hot=hot, cold=cold)[:, :3]
        assert colours.shape == want.shape and np.abs(colours - want).max() < 0.01  # the nearest of 256 entries


def test_markers_come_back_with_names_and_regions(tmp_path):
    take = face_take("sad", duration=0.5, seed=3).markers
    path = tmp_path / "markers.usda"
    save(take, path)
    back = load(path)
    assert back.kind == "markers" and back.names == take.names and back.regions == take.regions
    assert back.units == "cm"
    size = np.ptp(take.positions.reshape(-1, 3), axis=0).max()
    assert np.nanmax(np.abs(back.positions - take.positions)) < 1e-6 * size
    assert validation_errors(path) == []


def _face(n_frames=12):
    from rtedit.face.ict import load_default_face
    face = load_default_face()
    take = face_take("happy", duration=0.5, seed=2)
    weights = take.weights[:n_frames]
    vertices = np.stack([face.deform(w) for w in weights])
    return face, weights, vertices


def test_a_face_mesh_cache_comes_back(tmp_path):
    from rtedit.face.rig import vertex_normals
    face, _, vertices = _face()
    normals = np.stack([vertex_normals(v, face.quads) for v in vertices])
    path = tmp_path / "face.usdc"
    write_mesh_usd(path, vertices, face.quads, fps=120, units=face.units, normals=normals)
    back = load(path)
    size = np.ptp(vertices.reshape(-1, 3), axis=0).max()
    assert back.n_frames == len(vertices) and back.n_points == face.n_vertices
    assert np.abs(back.positions - vertices).max() < 1e-6 * size
    assert validation_errors(path) == []
    stage, UsdGeom = _stage(path)
    mesh = UsdGeom.Mesh(stage.GetPrimAtPath("/Root/Face"))
    assert np.abs(np.array(mesh.GetNormalsAttr().Get(5)) - normals[5]).max() < 1e-6


def test_components_as_blend_shapes_come_back(tmp_path):
    face, weights, _ = _face()
    used = np.flatnonzero(np.abs(weights).max(axis=0) > 0.05)[:6]  # a face's moving expressions as components
    shapes = np.asarray(face.expression_deltas[used], dtype=np.float64)
    path = tmp_path / "shapes.usda"
    write_mesh_usd(path, face.vertices, face.quads, fps=120, units="cm", shapes=shapes, weights=weights[:, used],
                   shape_names=[face.expression_names[i] for i in used])
    back = load(path)
    want = face.vertices + np.einsum("fk,kvc->fvc", weights[:, used], shapes)
    size = np.ptp(face.vertices, axis=0).max()
    assert back.n_frames == len(weights) and np.abs(back.positions - want).max() < 1e-6 * size
    assert validation_errors(path) == []


def test_component_motions_side_by_side_each_their_own_figure(tmp_path):
    walks = [generate(style, cycles=1)[:30] for style in ("walk", "run", "sneak")]
    path = tmp_path / "grid.usdc"
    save_usd_side_by_side(walks, path, names=["C1", "C2", "C3"])
    stage, UsdGeom = _stage(path)
    roots = [stage.GetPrimAtPath(f"/Root/C{k}") for k in (1, 2, 3)]
    assert all(r.IsValid() and r.GetTypeName() == "SkelRoot" for r in roots)
    x = [UsdGeom.Xformable(r).ComputeLocalToWorldTransform(0).ExtractTranslation()[0] - m.translations[0, 0, 0]
         for r, m in zip(roots, walks)]  # a SkelRoot carries its figure's place and its root's path
    assert x[0] == pytest.approx(0, abs=1e-12) and x[1] > height(walks[0]) * 0.5 and x[2] > x[1]
    assert validation_errors(path) == []


def test_units_are_guessed_from_the_body_and_set_by_the_caller(mocap, tmp_path):
    assert load(clip_path(mocap, "bandai/dataset-1_walk_normal_001.bvh")).units == "cm"
    assert load(clip_path(mocap, "xia/angry_13_000.bvh")).units == "6.2 cm"
    assert guess_units(170.0) == "cm" and guess_units(1.7) == "m" and guess_units(1700) == "mm"
    assert meters_per_unit("5.64 cm") == pytest.approx(0.0564)
    with stated_units("2.54 cm"):
        m = load(clip_path(mocap, "cmu/09_01.bvh"))
    assert m.units == "2.54 cm"
    save(m[:5], tmp_path / "m.npz")
    assert load(tmp_path / "m.npz").units == "2.54 cm"
    save(m[:5], tmp_path / "m.usda")
    assert load(tmp_path / "m.usda").units == "in"  # the stage holds metres per unit: 0.0254


NO_PXR = """
import importlib.abc, sys
class NoPxr(importlib.abc.MetaPathFinder):  # as if usd-core were not installed
    def find_spec(self, name, path=None, target=None):
        if name == "pxr" or name.startswith("pxr."):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
sys.meta_path.insert(0, NoPxr())
import rtedit.cli.face_commands as commands
read = commands.load
def reading(*args, **kwargs):  # the commands' first work: reading the inputs (then fitting, editing...)
    print("reading the inputs", flush=True)
    return read(*args, **kwargs)
commands.load = reading
"""


def _cli(*args, block_pxr=False):
    code = (NO_PXR if block_pxr else "import sys\n") + "from rtedit.cli import main\nsys.exit(main(sys.argv[1:]))"
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=60,
                          check=False)


def test_info_prints_the_units_and_units_sets_them(mocap):
    clip = str(clip_path(mocap, "cmu/09_01.bvh"))
    r = _cli("info", clip)
    assert r.returncode == 0, r.stderr
    assert "units     5.7 cm (guessed from the body's height" in r.stdout
    r = _cli("info", "--units", "2.54 cm", clip)
    assert r.returncode == 0 and "units     2.54 cm\n" in r.stdout, r.stdout + r.stderr
    r = _cli("info", "--units", "furlongs", clip)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "unknown unit 'furlongs'" in r.stderr


@pytest.mark.parametrize("units", ["1e400 m", "1e-9 m", "2e6 m", "0 cm", "furlongs"])
def test_units_beyond_a_sane_length_are_a_usage_error_naming_the_option(mocap, tmp_path, units):
    clip = str(clip_path(mocap, "cmu/09_01.bvh"))
    out = tmp_path / "out.usda"
    for args in (("info", clip), ("edit", clip, "--scale", "1:1.5", "-o", str(out))):
        r = _cli(*args, "--units", units)
        assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stdout + r.stderr
        assert r.stderr.startswith(f"rtedit: error: --units: ") and "inf" not in r.stderr, r.stderr
    assert list(tmp_path.iterdir()) == []


def test_a_stage_whose_metres_per_unit_is_no_length_is_one_line(tmp_path):
    bad = tmp_path / "inf.usda"
    bad.write_text('#usda 1.0\n(\n  metersPerUnit = inf\n)\ndef Points "P" {\n  point3f[] points = [(0,0,0)]\n}\n')
    r = _cli("info", str(bad))
    assert r.returncode == 1 and r.stderr.count("\n") == 1, r.stderr
    assert r.stderr.startswith(f"rtedit: error: {bad}: metersPerUnit inf is not a length of 1e-06 to 1e+06 m")


@pytest.mark.parametrize("command", ["edit", "decompose"])
def test_without_usd_core_a_usd_output_is_refused_before_any_work(mocap, tmp_path, command):
    walk, run = (str(clip_path(mocap, f"cmu/{name}.bvh")) for name in ("09_01", "35_01"))
    args = ["edit", walk, "--scale", "1:1.5"] if command == "edit" else ["decompose", walk, run, "-k", "6"]
    out = tmp_path / "out.usd"
    r = _cli(*args, "-o", str(out), block_pxr=True)
    assert "reading the inputs" not in r.stdout, "refused only after the work: " + r.stderr
    assert r.returncode != 0 and r.stderr.count("\n") == 1, r.stderr
    assert f'{out}: USD files need usd-core: pip install -e ".[usd]"' in r.stderr and "Traceback" not in r.stderr
    assert list(tmp_path.iterdir()) == []
    if command == "edit":  # without usd-core, other outputs are written (and the work is seen to start)
        r = _cli(*args, "-o", str(tmp_path / "out.bvh"), block_pxr=True)
        assert r.returncode == 0 and "reading the inputs" in r.stdout, r.stderr
        assert [p.name for p in tmp_path.iterdir()] == ["out.bvh"]


BAD_USD = {
    "empty.usda": ("#usda 1.0\n", "holds no skeleton, point cloud or mesh rtedit reads"),
    "order.usda": ('#usda 1.0\ndef Skeleton "S" {\n  uniform token[] joints = ["A/B", "A"]\n}\n',
                   "skeleton /S is not one USD can pose"),
    "ids.usda": (('#usda 1.0\ndef Points "P" {\n  point3f[] points.timeSamples = { 0: [(0,0,0), (1,1,1)], '
                 '1: [(0,0,0)] }\n  int64[] ids.timeSamples = { 0: [1, 2], 1: [1, 2] }\n}\n'),
                 "/P at time 1: 1 points but 2 ids"),
    "nan_cloud.usda": (('#usda 1.0\ndef Points "P" {\n  point3f[] points.timeSamples = { 0: [(0,0,0)], '
                       '1: [(0,nan,0), (1,1,1)] }\n}\n'), "/P at time 1: point 0 is not finite"),
    "shapes.usda": (('#usda 1.0\ndef Mesh "M" (prepend apiSchemas = ["SkelBindingAPI"]) {\n'
                    '  point3f[] points = [(0,0,0), (1,0,0), (0,1,0)]\n  int[] faceVertexCounts = [3]\n'
                    '  int[] faceVertexIndices = [0, 1, 2]\n  uniform token[] skel:blendShapes = ["a"]\n}\n'),
                    "/M has blend shapes but no skeleton animating them"),
    "nan.usda": (('#usda 1.0\ndef Skeleton "S" (prepend apiSchemas = ["SkelBindingAPI"]) {\n'
                 '  uniform token[] joints = ["A"]\n  uniform matrix4d[] bindTransforms = '
                 '[((1,0,0,0),(0,1,0,0),(0,0,1,0),(0,0,0,1))]\n  uniform matrix4d[] restTransforms = '
                 '[((1,0,0,0),(0,1,0,0),(0,0,1,0),(0,0,0,1))]\n  rel skel:animationSource = </S/Anim>\n'
                 '  def SkelAnimation "Anim" {\n    uniform token[] joints = ["A"]\n'
                 '    quatf[] rotations.timeSamples = { 0: [(1,0,0,0)], 1: [(1,0,0,0)] }\n'
                 '    float3[] translations.timeSamples = { 0: [(0,0,0)], 1: [(0,nan,0)] }\n  }\n}\n'),
                 "/S: joint 'A' is not finite at time code 1"),
}


@pytest.mark.parametrize("name", sorted(BAD_USD))
def test_a_bad_usd_file_is_one_line(tmp_path, name):
    text, what = BAD_USD[name]
    bad = tmp_path / name
    bad.write_text(text)
    r = _cli("info", str(bad))
    assert r.returncode == 1 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, r.stderr
    assert r.stderr.startswith(f"rtedit: error: {bad}: {what}"), r.stderr


@pytest.mark.parametrize("relative", [True, False])
def test_a_usda_syntax_error_gives_its_line_and_column(tmp_path, relative):
    bad = tmp_path / "syn.usda"
    bad.write_text('#usda 1.0\ndef Xform "A" {\n}\nxformOp:translate = (1, 2)\n')
    name = "syn.usda" if relative else str(bad)
    r = subprocess.run([sys.executable, "-m", "rtedit", "info", name], capture_output=True, text=True, timeout=60,
                       check=False, cwd=tmp_path)
    assert r.returncode == 1 and r.stderr.count("\n") == 1, r.stderr
    assert r.stderr.startswith(f"rtedit: error: {name}:4:1: USD cannot read it: parse error"), r.stderr
    assert "::" not in r.stderr and "Failed to open layer" not in r.stderr, r.stderr


def test_a_truncated_usdc_is_one_line(tmp_path):
    m = generate("walk", cycles=1)[:20]
    save(m, tmp_path / "walk.usdc")
    cut = tmp_path / "cut.usdc"
    cut.write_bytes((tmp_path / "walk.usdc").read_bytes()[:4000])
    r = _cli("info", str(cut))
    assert r.returncode == 1 and r.stderr.count("\n") == 1, r.stderr
    assert "Sdf crate file corrupt, possibly truncated" in r.stderr and "crateFile.cpp" not in r.stderr


def test_a_foreign_z_up_point_cache_is_turned_y_up_and_timed_by_its_samples(tmp_path):
    """Another tool's cache: Z up, metres, samples on every second time code at 60 codes a second."""
    from pxr import Gf, Usd, UsdGeom, Vt
    path = tmp_path / "foreign.usda"
    stage = Usd.Stage.CreateNew(str(path))
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    stage.SetTimeCodesPerSecond(60)
    cloud = UsdGeom.Points.Define(stage, "/cache")
    for k, t in enumerate((0, 2, 4)):
        cloud.GetPointsAttr().Set(Vt.Vec3fArray([Gf.Vec3f(1, 2, 3 + k), Gf.Vec3f(0, 0, k)]), t)
    stage.GetRootLayer().Save()
    back = load(path)
    assert back.kind == "markers" and back.fps == 30 and back.units == "m" and back.n_frames == 3
    # Z up (x, y, z) is rtedit's Y up (x, z, -y)
    assert np.allclose(back.positions[2], [[1, 5, -2], [0, 2, 0]])


def test_a_point_cache_with_one_id_on_two_points_is_refused(tmp_path, capsys):
    from rtedit.cli import main
    path = tmp_path / "twice.usda"
    path.write_text('#usda 1.0\n(\n    defaultPrim = "P"\n    metersPerUnit = 1\n    upAxis = "Y"\n)\n\n'
                    'def Points "P"\n{\n    point3f[] points.timeSamples = { 0: [(0, 0, 0), (1, 0, 0)], '
                    '1: [(0, 1, 0), (1, 1, 0)] }\n    int64[] ids = [5, 5]\n}\n')
    assert main(["info", str(path)]) == 1
    err = capsys.readouterr().err
    assert "an id is given to two points" in err and err.count("\n") == 1, err
