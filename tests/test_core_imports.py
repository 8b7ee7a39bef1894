"""The numeric core never imports moderngl, glfw or imgui_bundle."""

from __future__ import annotations

import subprocess
import sys

CORE = ["rtedit", "rtedit.errors", "rtedit.io", "rtedit.io.bvh_reader", "rtedit.io.bvh_writer",
        "rtedit.io.point_files", "rtedit.io.describe", "rtedit.motion", "rtedit.motion.representations",
        "rtedit.motion.facing", "rtedit.motion.points_inverse", "rtedit.synth", "rtedit.synth.figures",
        "rtedit.cli"]

BLOCK = """
import importlib.abc, sys
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in ('moderngl', 'glfw', 'imgui_bundle', 'glcontext'):
            raise ImportError('blocked: ' + name)
sys.meta_path.insert(0, Block())
"""


def test_core_imports_and_works_with_gl_and_gui_blocked(tmp_path):
    code = BLOCK + "\n".join(f"import {m}" for m in CORE) + f"""
from rtedit.synth import generate
from rtedit.io.bvh_writer import write_bvh
from rtedit.io import load
from rtedit.motion.representations import get
m = generate('sneak', cycles=1)
write_bvh(m, {str(tmp_path / 's.bvh')!r})
x = get('points').encode(load({str(tmp_path / 's.bvh')!r}))
assert x.shape[1] == 93
print('ok')
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "ok"


def test_start_up_is_light():
    code = "import sys, rtedit.cli; bad = [m for m in ('scipy', 'sklearn', 'matplotlib', 'moderngl') if m in sys.modules]; print(bad)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.stdout.strip() == "[]", r.stdout + r.stderr
