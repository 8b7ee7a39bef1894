"""Particles drawn as soft sprites coloured by temperature (fire to smoke).

A :class:`ParticleLayer` draws one point sprite per particle with
``particle.vert`` / ``particle.frag``:

- its position and its temperature are reconstructed together on the GPU
  (:class:`ParticleReconstruction` puts the temperature in the w of the
  mean and of each mixing column, or of the per-frame buffer on the CPU
  path), so live weights recolour particles as they move them and a frame
  uploads only the coefficients;
- its colour and opacity come from the temperature ramp
  (:func:`~rtedit.motion.temperature_ramp.ramp_table`, uploaded once as a
  texture: the one source of the colours);
- the sprite is sized in world units (attenuated with distance), wider as
  it cools (smoke spreads), with a smooth falloff; by default as many
  overlap whatever the count (:func:`sprite_size`); sprites narrower than
  2.26 pixels are drawn that wide and give up light and opacity to hold as
  much as their size would, so a million particles read as a density
  rather than as noise;
- from :data:`SPLAT_ABOVE` particles a compute pass splats each sprite's
  light and opacity over the 2 x 2 pixels about its centre with integer
  atomics into sums the view's clouds share, and one pass over the
  rectangle of pixels they wrote composites them (order-independent:
  on a software rasteriser a point costs far more through the graphics
  pipeline than through a compute pass);
- premultiplied blending without sorting: glowing fire adds light, smoke
  hides what is behind it; depth is tested, not written;
- particles are drawn only between their first and last frame alive
  (one upload of two numbers each, made once);
- with :attr:`ParticleLayer.show_trails`, trajectories and the plume's
  top (:mod:`~rtedit.render.particle_trails`) over the sprites.
"""

from __future__ import annotations

from dataclasses import dataclass
from weakref import WeakKeyDictionary

import numpy as np

from rtedit.motion.temperature_ramp import GLOW, ramp_table
from rtedit.render import particle_trails
from rtedit.render.layers import Reconstruction
from rtedit.render.particle_trails import Trails

RAMP_SIZE = 256
SPLAT_ABOVE = 60_000  # particles: from this many the sprites are splatted by a compute pass
SPLAT_UNIT = 256.0    # fixed-point units of light and opacity in the splat's sums (16 bits: sums to 255)
DEFINES = {"RAMP_SIZE": f"{RAMP_SIZE}.0", "SPLAT_UNIT": f"{SPLAT_UNIT}"}
SMOKE_GROWTH = 1.8   # a cold sprite's width, times a hot one's
INTENSITY = 0.25     # a sprite's light and opacity at its centre, for a plume of many
COVER = 5.0          # the plume's sprites, seen from a side, overlap about COVER / (its share of its extent squared)
NONE_COVERED = np.array([1 << 30, 1 << 30, -1, -1], dtype=np.int32).tobytes()  # no pixel written yet
_pending: WeakKeyDictionary = WeakKeyDictionary()  # per renderer, the viewports splatted and not yet composited


class ParticleReconstruction(Reconstruction):
    """A :class:`~rtedit.render.layers.Reconstruction` whose points carry a temperature in w.

    Parameters
    ----------
    ctx : moderngl.Context
    mean : ndarray of shape (n_points, 3)
    mixing : ndarray of shape (n_points, 3, k), optional
    temperature : ndarray of shape (n_points, k + 1), optional
        Column 0 the temperature's mean, column ``1 + i`` what component
        ``i``'s coefficient adds (the GPU path); ``None`` on the CPU path,
        where :meth:`set_frame` takes each frame's temperatures.
    per_frame : bool
    """

    def __init__(self, ctx, mean, mixing=None, temperature=None, *, per_frame: bool = False):
        super().__init__(ctx, mean, mixing, per_frame=per_frame)
        if temperature is not None:
            basis = np.frombuffer(self.basis.read(), dtype="f4").reshape(self.k + 1, self.n_points, 4).copy()
            basis[..., 3] = np.asarray(temperature, dtype=np.float64).T
            self.basis.write(basis.tobytes())

    def set_temperature(self, temperature) -> None:
        """Per-point temperatures (n_points,) added to the reconstructed ones, uploaded with the next ``frame``."""
        self._frame_buf[:, 3] = temperature

    def set_frame(self, coeffs=None, root=None, frame=None, temperature=None) -> None:
        """As :meth:`Reconstruction.set_frame`; ``temperature`` (n_points,) goes with ``frame`` on the CPU path."""
        if temperature is not None:
            self.set_temperature(temperature)
        super().set_frame(coeffs, root, frame)


@dataclass(eq=False)
class ParticleLayer:
    """Particles as soft temperature-coloured sprites.

    Attributes
    ----------
    recon : ParticleReconstruction
    size : float
        A hot sprite's width in world units (cold ones are
        :data:`SMOKE_GROWTH` times wider).
    cold, hot : float
        The temperatures drawn as grey smoke and as white-yellow.
    lifetimes : ndarray of shape (n_points, 2) or None
        First and last frame each particle is alive (``None``: always).
    intensity : float
        A sprite's light and opacity at its centre (default
        :func:`sprite_intensity`).
    show_trails : bool
        Draw :attr:`trails` (the track keeps them up to date while shown).
    trails : Trails or None
    frame : float
        The frame drawn (set by the track each frame).
    label : str
    """

    recon: ParticleReconstruction
    size: float
    cold: float
    hot: float
    lifetimes: np.ndarray | None = None
    intensity: float | None = None
    show_trails: bool = False
    trails: Trails | None = None
    frame: float = 0.0
    label: str = ""

    def __post_init__(self):
        if self.intensity is None:
            self.intensity = sprite_intensity(self.recon.n_points)

    @property
    def splatted(self) -> bool:
        """Whether the sprites are splatted by a compute pass (:data:`SPLAT_ABOVE` particles or more)."""
        return self.recon.n_points >= SPLAT_ABOVE

    def prepare(self, renderer, camera, viewport) -> None:
        """The compute half, before anything is drawn in the frame (the renderer calls it): large clouds'
        sprites splatted into the view's two sum images (:func:`_view_sums`)."""
        if not self.splatted:
            return
        *images, covered = _view_sums(renderer, viewport)
        pending = _pending.setdefault(renderer, set())
        if tuple(viewport) not in pending:  # the view's first cloud this frame
            pending.add(tuple(viewport))
            covered.write(NONE_COVERED)
        renderer.ctx.memory_barrier()  # the last composite's zeroing done
        for unit, image in enumerate(images):
            image.bind_to_image(unit, read=True, write=True)
        covered.bind_to_storage_buffer(4)
        prog = renderer.shaders.compute("particle_splat.comp", defines=DEFINES)
        self._look(renderer, prog, camera, viewport)
        prog["viewport_size"].value = (int(viewport[2]), int(viewport[3]))
        prog.run((self.recon.n_points + 255) // 256)
        renderer.ctx.memory_barrier()

    def draw(self, renderer, vp: bytes, camera, viewport) -> None:
        """Draw the sprites (the renderer calls this for the layer), then the trails if shown."""
        ctx, mgl = renderer.ctx, renderer.moderngl
        ctx.enable(mgl.BLEND)
        ctx.blend_func = mgl.ONE, mgl.ONE_MINUS_SRC_ALPHA
        target = ctx.fbo  # depth is tested, not written (the bound framebuffer holds the mask)
        target.depth_mask = False
        if self.splatted and tuple(viewport) in _pending.get(renderer, ()):
            _pending[renderer].discard(tuple(viewport))  # the view's other splatted layers are in these sums
            prog = renderer.shaders.program("particle_splat.vert", "particle_splat.frag", defines=DEFINES)
            *images, covered = _view_sums(renderer, viewport)
            for unit, image in enumerate(images):
                image.bind_to_image(unit, read=True, write=True)
            covered.bind_to_storage_buffer(4)
            prog["viewport_origin"].value = (int(viewport[0]), int(viewport[1]))
            prog["viewport_size"].value = (int(viewport[2]), int(viewport[3]))
            renderer._shared_vao("particle splat", prog).render(mgl.TRIANGLE_STRIP, vertices=4)
        elif not self.splatted:
            prog = renderer.shaders.program("particle.vert", "particle.frag", defines=DEFINES)
            self._look(renderer, prog, camera, viewport)
            ctx.enable(mgl.PROGRAM_POINT_SIZE)
            renderer._shared_vao("particles", prog).render(mgl.POINTS, vertices=self.recon.n_points)
            ctx.disable(mgl.PROGRAM_POINT_SIZE)
        ctx.disable(mgl.BLEND)
        if self.show_trails and self.trails is not None:
            particle_trails.draw(renderer, self.trails, self, self.recon.world, vp, self.frame)
        target.depth_mask = True

    def _look(self, renderer, prog, camera, viewport) -> None:
        """The uniforms of particle_look.glsl, the reconstruction, the ramp and the lifetimes bound."""
        ctx = renderer.ctx
        renderer._gpu.get(renderer, "particle ramp", lambda: (_ramp_texture(ctx),))[0].use(2)
        self.recon.bind(prog)
        if self.lifetimes is not None:
            renderer._gpu.get(self, "lifetimes", lambda: (ctx.buffer(self.lifetimes.astype("f4").tobytes()),))[0] \
                .bind_to_storage_buffer(3)
        prog["use_lifetimes"].value = self.lifetimes is not None
        prog["view_projection"].write(camera.view_projection(viewport[2] / max(viewport[3], 1)).astype("f4"))
        prog["sprite_size"].value = float(self.size)
        prog["smoke_growth"].value = SMOKE_GROWTH
        prog["viewport_height"].value = float(viewport[3])
        prog["focal"].value = float(1.0 / np.tan(np.radians(camera.fov) / 2))
        prog["frame"].value = float(self.frame)
        prog["cold"].value, prog["hot"].value = float(self.cold), float(self.hot)
        prog["intensity"].value = float(self.intensity)
        prog["ramp"].value = 2
        prog["glow"].value = GLOW


def _view_sums(renderer, viewport) -> tuple:
    """The splat's two sum images of ``viewport`` (red | green << 16, blue | opacity << 16 a pixel), zero at
    first: the composite sets back to zero what it reads; and the buffer of the rectangle of pixels written
    (lowest x, y, highest x, y). Every splatted layer of a view adds into the same ones, so a view composites
    once however many clouds it shows, and only where they are (a pass over pixels costs the CPU)."""
    size = (int(viewport[2]), int(viewport[3]))

    def make():
        zero = np.zeros(size[0] * size[1], dtype=np.uint32).tobytes()
        images = tuple(renderer.ctx.texture(size, 1, zero, dtype="u4") for _ in range(2))
        return images + (renderer.ctx.buffer(NONE_COVERED),)

    return renderer._gpu.get(renderer, f"particle sums {tuple(int(v) for v in viewport)}", make)


def _ramp_texture(ctx):
    texture = ctx.texture((RAMP_SIZE, 1), 4, ramp_table(RAMP_SIZE).tobytes(), dtype="f4")
    texture.filter = (ctx.LINEAR, ctx.LINEAR)
    texture.repeat_x = texture.repeat_y = False
    return texture


def lifetimes(motion, rows: tuple) -> np.ndarray | None:
    """First and last frame alive of each particle in ``rows`` of ``motion``, counted from ``rows[0]``.

    Returns
    -------
    ndarray of shape (n_points, 2), or ``None`` when every particle is always alive
        A particle never alive gets ``(inf, -inf)``.
    """
    if motion.alive is None:
        return None
    birth, death = motion.lifetimes()
    out = np.stack([birth - rows[0], death - rows[0]], axis=1).astype(np.float64)
    out[birth < 0] = (np.inf, -np.inf)
    return out


def sprite_size(samples: np.ndarray) -> float:
    """The default sprite width for particles at ``samples`` (frames, n, 3).

    ``extent * sqrt(COVER / n)``: seen from any side, the sprites of the
    plume overlap a fixed number of times whatever their count, so it reads
    as a body of fire and smoke, and what a frame fills (the cost on a
    software rasteriser) does not grow with the particles; a million make
    sprites smaller than a pixel (they give up opacity instead).
    """
    some = samples[:: max(1, samples.shape[0] // 24)]  # some 24 frames spread over the clip
    extent = float(np.ptp(some.reshape(-1, 3), axis=0).max())
    return extent * float(np.sqrt(COVER / max(samples.shape[1], 1)))


def sprite_intensity(n_points: int) -> float:
    """A sprite's light and opacity at its centre for ``n_points`` particles of :func:`sprite_size`.

    As many overlap along a line of sight whatever their count, so their
    light adds up to about the same: fire stays fire, not a white blot,
    and smoke lets some light through. Fewer than a few hundred particles
    hardly overlap and draw at full strength.
    """
    return float(np.clip(INTENSITY * (max(n_points, 1) / 500.0) ** -0.25, INTENSITY, 0.8))
