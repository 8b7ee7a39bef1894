"""The numeric core never imports moderngl, glfw or imgui_bundle.

A fresh interpreter blocks those modules, finds every module of rtedit with
``pkgutil.walk_packages`` (so new modules are covered without editing this
file) and imports each one, outside the packages listed in ``EXCLUDED``.
"""

from __future__ import annotations

import json
import subprocess
import sys

BLOCKED = ("moderngl", "glfw", "imgui_bundle", "glcontext")

# Modules whose job is to reach the GPU or the window; each with the reason.
EXCLUDED = {
    "rtedit.render": "the renderer: the one package that imports moderngl",
    "rtedit.app": "the editor: the one package that imports imgui_bundle and glfw",
    "rtedit.batch": "renders libraries of clips: calls into rtedit.render",
    "rtedit.cli": "the entry point: its commands call into rtedit.render and rtedit.app",
    "rtedit.__main__": "runs the command line when imported",
}

BLOCK = f"""
import importlib.abc, sys


class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in {BLOCKED!r}:
            raise ImportError('blocked: ' + name)


sys.meta_path.insert(0, Block())
"""

IMPORT_ALL = BLOCK + f"""
import importlib, json, pkgutil, traceback

import rtedit

EXCLUDED = {sorted(EXCLUDED)!r}
failures = {{}}


def record(name):
    failures[name] = traceback.format_exc().strip().splitlines()[-1]


names = ['rtedit']
for top in pkgutil.iter_modules(rtedit.__path__, 'rtedit.'):
    if top.name in EXCLUDED:
        continue
    names.append(top.name)
    if top.ispkg:
        try:
            package = importlib.import_module(top.name)
        except Exception:
            record(top.name)
            continue
        names += [m.name for m in pkgutil.walk_packages(package.__path__, top.name + '.', onerror=record)]
for name in names:
    try:
        importlib.import_module(name)
    except Exception:
        record(name)
try:
    import moderngl
    blocked = False
except ImportError:
    blocked = True
print(json.dumps({{'modules': names, 'failures': failures, 'blocked': blocked}}))
"""


def test_every_core_module_imports_with_gl_and_gui_blocked():
    r = subprocess.run([sys.executable, "-c", IMPORT_ALL], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    found = json.loads(r.stdout)
    assert found["blocked"]
    assert found["failures"] == {}
    # The walk reaches every core package, the ones once left out of a hand-made list too.
    for name in ("rtedit.errors", "rtedit.motion.representations", "rtedit.io.bvh_reader", "rtedit.synth.gait",
                 "rtedit.decompose.ica", "rtedit.edit.transfer", "rtedit.analysis.metrics"):
        assert name in found["modules"]
    assert not [m for m in found["modules"] if any(m == e or m.startswith(e + ".") for e in EXCLUDED)]


def test_core_works_with_gl_and_gui_blocked(tmp_path):
    code = BLOCK + f"""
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
