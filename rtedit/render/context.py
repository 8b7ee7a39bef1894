"""OpenGL contexts: the one place that creates them.

Headless rendering uses EGL (Mesa's llvmpipe works with no GPU and no
display), with OSMesa as a fallback; an editor window's context is attached
to when it is already current. The renderer takes a context and a
framebuffer and never knows which kind it has.
"""

from __future__ import annotations

from rtedit.errors import RteditError

REQUIRED_VERSION = 430


class ContextError(RteditError):
    """No OpenGL 4.3 context could be made."""


def headless_context():
    """A standalone OpenGL 4.3+ context, by EGL, else OSMesa."""
    import moderngl
    errors = []
    for backend in ("egl", "osmesa"):
        try:
            ctx = moderngl.create_standalone_context(require=REQUIRED_VERSION, backend=backend)
        except Exception as e:  # glcontext raises plain Exception with the loader's message
            errors.append(f"{backend}: {str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__}")
            continue
        return ctx
    raise ContextError("no headless OpenGL 4.3 context could be made (" + "; ".join(errors) + "). Install "
                       "Mesa's EGL and llvmpipe driver (Debian: apt-get install libegl1 libgl1-mesa-dri) "
                       "or OSMesa (libosmesa6)")


def attach_context():
    """The context that is current on this thread (an editor window's)."""
    import moderngl
    try:
        ctx = moderngl.create_context(require=REQUIRED_VERSION)
    except Exception as e:
        raise ContextError(f"cannot attach to the current OpenGL context: {e}") from None
    return ctx
