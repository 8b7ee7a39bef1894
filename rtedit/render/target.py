"""The offscreen image the renderer draws into: colour and depth, antialiased, resolved for read-back."""

from __future__ import annotations

import numpy as np

from rtedit.render.shaders import ShaderLibrary


def is_software(ctx) -> bool:
    """Whether the context renders on the CPU (Mesa llvmpipe, softpipe, swrast)."""
    name = ctx.info.get("GL_RENDERER", "").lower()
    return any(n in name for n in ("llvmpipe", "softpipe", "swrast", "software"))


class Target:
    """An offscreen colour + depth target, antialiased, resolved for read-back and display.

    Parameters
    ----------
    ctx : moderngl.Context
    size : (width, height)
        In pixels.
    shaders : ShaderLibrary
        Where the FXAA program comes from (the renderer's, compiled once).
    antialias : {"auto", "msaa", "fxaa", "none"}
        ``msaa``: 4x multisampling, the best edges (about 2-3x the frame time
        in software rendering); ``fxaa``: one post pass (about 20 ms at
        1280x720 on llvmpipe); ``none``; ``auto`` (default): ``msaa`` on a
        hardware GPU, ``none`` on a software rasteriser, where interaction
        comes first.

    Attributes
    ----------
    msaa : moderngl.Framebuffer
        What the renderer draws into.
    resolved : moderngl.Framebuffer
        Holds :attr:`texture` (the same framebuffer as :attr:`msaa` without antialiasing).
    texture : moderngl.Texture
        The antialiased RGBA image, shape (height, width, 4), after :meth:`resolve`.
    """

    def __init__(self, ctx, size: tuple[int, int], shaders: ShaderLibrary, antialias: str = "auto"):
        if antialias == "auto":
            antialias = "none" if is_software(ctx) else "msaa"
        if antialias not in ("fxaa", "msaa", "none"):
            raise ValueError(f"antialias must be auto, msaa, fxaa or none, not {antialias!r}")
        self.ctx = ctx
        self.size = (int(size[0]), int(size[1]))
        self.antialias = antialias
        samples = min(4, ctx.max_samples) if antialias == "msaa" else 0
        self.shaders = shaders
        self.texture = ctx.texture(self.size, 4)
        self.texture.filter = (ctx.LINEAR, ctx.LINEAR)
        if samples:
            color = ctx.renderbuffer(self.size, 4, samples=samples)
        elif antialias == "fxaa":
            color = self._scene_texture = ctx.texture(self.size, 4)
            self._scene_texture.filter = (ctx.LINEAR, ctx.LINEAR)
        else:
            color = self.texture  # no antialiasing: draw straight into the displayed texture
        depth = ctx.depth_renderbuffer(self.size, samples=samples)
        self.msaa = ctx.framebuffer(color_attachments=[color], depth_attachment=depth)
        self.resolved = self.msaa if antialias == "none" else ctx.framebuffer(color_attachments=[self.texture])
        self._fxaa = None
        self._owned = {id(o): o for o in (self.msaa, self.resolved, color, depth, self.texture)}

    def resolve(self) -> None:
        """Make :attr:`texture` hold the antialiased image."""
        if self.antialias == "fxaa":
            if self._fxaa is None:
                self._fxaa = self.ctx.vertex_array(self.shaders.program("fullscreen.vert", "fxaa.frag"), [])
                self._owned[id(self._fxaa)] = self._fxaa
            self.resolved.use()
            self.ctx.viewport = (0, 0) + self.size
            self._scene_texture.use(0)
            self._fxaa.program["image"].value = 0
            self._fxaa.render(vertices=3)
        elif self.antialias == "msaa":
            self.ctx.copy_framebuffer(self.resolved, self.msaa)

    def read(self) -> np.ndarray:
        """RGB image, shape (height, width, 3), uint8, top row first."""
        self.resolve()
        data = np.frombuffer(self.resolved.read(components=3, alignment=1), dtype=np.uint8)
        return data.reshape(self.size[1], self.size[0], 3)[::-1]

    def release(self) -> None:
        """Release the framebuffers, their attachments and the FXAA pass."""
        for obj in self._owned.values():
            obj.release()
