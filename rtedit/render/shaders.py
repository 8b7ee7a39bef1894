"""Shader programs loaded by name from the ``rtedit.shaders`` resource package.

``#include "file.glsl"`` is resolved (once per file), ``#define``s are
inserted after ``#version``, compile and link errors raise
:class:`ShaderError` with the program's name and the driver's log, and
programs are cached per context.
"""

from __future__ import annotations

import re
from importlib import resources

from rtedit.errors import RteditError

_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$', re.MULTILINE)
DEFAULT_DEFINES = {"MAX_COEFFS": 64}


class ShaderError(RteditError):
    """A shader failed to load, compile or link."""

    def __init__(self, name: str, log: str):
        self.name = name
        self.log = log
        super().__init__(f"shader {name!r}: {log.strip()}")


def source(filename: str) -> str:
    """The text of one file in the shaders folder."""
    try:
        return resources.files("rtedit.shaders").joinpath(filename).read_text(encoding="utf-8")
    except (FileNotFoundError, OSError):
        raise ShaderError(filename, "file not found in the rtedit.shaders package") from None


def preprocess(filename: str, defines: dict | None = None) -> str:
    """Resolve includes and add defines after the ``#version`` line."""
    seen: set[str] = set()

    def expand(name: str) -> str:
        if name in seen:
            return ""
        seen.add(name)
        return _INCLUDE.sub(lambda m: expand(m.group(1)), source(name))

    text = expand(filename)
    lines = text.split("\n")
    if not lines or not lines[0].startswith("#version"):
        raise ShaderError(filename, "the first line must be #version")
    merged = dict(DEFAULT_DEFINES)
    merged.update(defines or {})
    extra = [f"#define {k} {v}" for k, v in merged.items()]
    return "\n".join([lines[0], *extra, "#line 2", *lines[1:]])


class ShaderLibrary:
    """Compiled programs of one context, by (vertex, fragment, defines)."""

    def __init__(self, ctx):
        self.ctx = ctx
        self._cache: dict = {}

    def program(self, vertex: str, fragment: str | None = None, *, defines: dict | None = None,
                varyings: tuple = ()):
        key = (vertex, fragment, tuple(sorted((defines or {}).items())), varyings)
        if key not in self._cache:
            name = f"{vertex} + {fragment}" if fragment else vertex
            vs = preprocess(vertex, defines)
            fs = preprocess(fragment, defines) if fragment else None
            try:
                self._cache[key] = self.ctx.program(vertex_shader=vs, fragment_shader=fs, varyings=varyings)
            except Exception as e:  # moderngl.Error carries the driver's log
                raise ShaderError(name, str(e)) from None
        return self._cache[key]

    def compute(self, name: str, *, defines: dict | None = None):
        key = ("compute", name, tuple(sorted((defines or {}).items())))
        if key not in self._cache:
            try:
                self._cache[key] = self.ctx.compute_shader(preprocess(name, defines))
            except Exception as e:
                raise ShaderError(name, str(e)) from None
        return self._cache[key]

    def release(self) -> None:
        """Release every program compiled so far."""
        for program in self._cache.values():
            program.release()
        self._cache.clear()
