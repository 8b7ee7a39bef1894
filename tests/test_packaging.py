"""Shaders and the built-in face ship inside a built wheel and resolve from the editable install."""

from __future__ import annotations

import subprocess
import sys
import zipfile

from conftest import REPO


def test_shaders_resolve_in_this_install():
    from rtedit.render.shaders import preprocess, source
    assert '#include "reconstruct.glsl"' in source("points.vert")
    text = preprocess("points.vert")
    assert "vec3 reconstruct(int j)" in text and "#define MAX_COEFFS" in text.split("\n")[1]


def test_face_asset_resolves_in_this_install():
    from rtedit.face import load_default_face
    face = load_default_face()
    assert face.n_vertices == 11248 and face.face_vertex_count == 9409 and "jawOpen" in face.expression_names


def test_wheel_contains_the_shaders_the_face_and_every_module(tmp_path):
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w",
                        str(tmp_path), str(REPO)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    wheel = next(tmp_path.glob("rtedit-*.whl"))
    names = set(zipfile.ZipFile(wheel).namelist())
    shaders = {p.name for p in (REPO / "shaders").iterdir() if p.suffix in (".glsl", ".vert", ".frag", ".comp")}
    assert {f"rtedit/shaders/{s}" for s in shaders} <= names
    assert {"rtedit/face_assets/ict_face.npz", "rtedit/face_assets/ICT-FaceKit-LICENSE.txt"} <= names
    modules = {str(p.relative_to(REPO)) for p in (REPO / "rtedit").rglob("*.py")}
    assert modules <= names, sorted(modules - names)
