"""Tracks of particles drawn as soft temperature-coloured sprites.

- :class:`ParticleModelTrack` (GPU path): a model of particles. The
  temperature is reconstructed with the positions, ``T = T0 + sum_i c_i B_i``
  per particle: from the model's own temperature columns when it was
  decomposed with ``--attributes temperature``, otherwise ``T0, B`` are the
  least-squares fit of each particle's recorded temperature on the model's
  sources (over the frames drawn). A component motion (Eq. 3) is then
  coloured by its own temperature, and an edit recolours what it moves.
  With ``keep_residual`` the temperature's residual goes up with the
  positions' each frame, so the view is the data, colours too.
- :class:`ParticlePointsTrack` (CPU path): a particle file as recorded,
  its temperatures uploaded with the positions each frame.

Particles without a temperature are drawn in the ramp's orange.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from rtedit.decompose.particles import is_particles
from rtedit.motion.temperature_ramp import temperature_range
from rtedit.render.particle_layer import ParticleLayer, ParticleReconstruction, lifetimes, sprite_size
from rtedit.render.particle_trails import Trails, followed_particles, top_sets
from rtedit.render.tracks import ModelTrack, PointsTrack, _lerp_rows

UNKNOWN = 0.6  # ramp position of particles without a temperature (orange)


def is_particle_model(model) -> bool:
    """Whether ``model`` was fitted on particles."""
    return is_particles(model.data_.reference)


def _shown(motion, rows: tuple):
    """Recorded temperatures (frames, n) or ``None``, and the alive mask, of ``rows`` of ``motion``."""
    rows = slice(*rows)
    t = motion.attributes.get("temperature")
    alive = None if motion.alive is None else motion.alive[rows]
    return (None if t is None else np.asarray(t[rows], dtype=np.float64)), alive


def _range(temperature, alive) -> tuple:
    """``(cold, hot)`` of the recorded temperatures, measured on some 24 frames spread over them."""
    if temperature is None:
        return 0.0, 1.0
    step = max(1, temperature.shape[0] // 24)
    return temperature_range(temperature[::step], None if alive is None else alive[::step])


def temperature_basis(model, rows: tuple) -> np.ndarray | None:
    """``[T0, B_1 .. B_k]`` per particle, shape (n, k + 1), for the model's ``rows``; ``None`` without temperatures.

    Exact for a model decomposed with the temperature; otherwise the
    least-squares fit of the recorded temperature on ``[1, u(t)]``.
    """
    fd = model.data_
    n = fd.reference.n_points
    if "temperature" in getattr(fd, "attribute_names", ()):
        j = fd.attribute_names.index("temperature")
        cols = slice(3 * n + j * n, 3 * n + (j + 1) * n)
        scale = fd.attribute_scales[j]
        return np.concatenate([model.mean_[cols, None], model.mixing_[cols]], axis=1) / scale
    temperature, _ = _shown(fd.reference, rows)
    if temperature is None:
        return None
    u = model.sources_[slice(*rows)]
    design = np.concatenate([np.ones((u.shape[0], 1)), u], axis=1)
    return (np.linalg.pinv(design) @ temperature).T


def _births(layer: ParticleLayer, followed: np.ndarray) -> np.ndarray:
    return np.zeros(followed.size) if layer.lifetimes is None else layer.lifetimes[followed, 0]


@lru_cache(maxsize=4)
def _model_look(model, rows: tuple) -> tuple:
    """What every track of ``model``'s ``rows`` draws alike (the grid's cells share it): the temperature basis
    (n, k + 1), ``(cold, hot)``, the lifetimes, the sprite size and the temperature's residual (frames, n)."""
    fd = model.data_
    temperature, alive = _shown(fd.reference, rows)
    basis = temperature_basis(model, rows)
    if basis is None:
        basis = np.zeros((fd.reference.n_points, model.n_components_ + 1))
        basis[:, 0] = UNKNOWN
    residual = None if temperature is None else temperature - basis[:, 0] - model.sources_[slice(*rows)] @ basis[:, 1:].T
    positions = fd.reference.positions[slice(*rows)]
    return basis, _range(temperature, alive), lifetimes(fd.reference, rows), sprite_size(positions), residual


class ParticleModelTrack(ModelTrack):
    """A model of particles through the GPU path, as sprites (see :class:`~rtedit.render.tracks.ModelTrack`).

    ``every`` (a keyword): draw every so many-th particle only, each sprite ``sqrt(every)`` times wider
    (thumbnails: the plume keeps its look at a fraction of the cost).
    """

    _trails_key = None

    def __init__(self, ctx, model, *, every: int = 1, **kwargs):
        self.every = max(1, int(every))
        super().__init__(ctx, model, **kwargs)

    def _kept_points(self) -> slice:
        return slice(None, None, self.every)

    def _point_layer(self, ctx, mean, mixing, samples, point_size, label):
        kept = self._kept_points()
        basis, (cold, hot), life, size, residual = _model_look(self.model, self.rows)
        # With the positions' residual, the temperature's: the view is the data.
        self.temperature_residual = residual[:, kept] if self.residual is not None and residual is not None \
            else None
        recon = ParticleReconstruction(ctx, mean, mixing, basis[kept], per_frame=self.residual is not None)
        size = size * np.sqrt(self.every) if point_size is None else point_size
        return ParticleLayer(recon, size, cold, hot, None if life is None else life[kept], label=label)

    def positions_of(self, t: float, every: int) -> np.ndarray:
        """World positions of every ``every``-th particle at frame ``t`` (for framing), shape (m, 3)."""
        mean, mixing = self._flat
        p = mean.reshape(-1, 3)[::every] + mixing.reshape(-1, 3, self.k)[::every] @ self.coefficients(t)
        return self._world(p + _lerp_rows(self.root, t), t)[:, :3]

    def set_frame(self, t: float) -> None:
        self.layer.frame = t
        if self.layer.show_trails:
            self._update_trails()
        if self.temperature_residual is not None:
            self.layer.recon.set_temperature(_lerp_rows(self.temperature_residual, t))
        super().set_frame(t)

    def _update_trails(self) -> None:
        """The trails for the coefficients as they are now (the followed particles and the top, linear in them)."""
        key = (self.weights.tobytes(), self.offsets.tobytes(), self.mask.tobytes())
        if self.layer.trails is not None and key == self._trails_key:
            return
        if self.layer.trails is None:
            ref, rows, kept = self.model.data_.reference, slice(*self.rows), self._kept_points()
            positions, alive = ref.positions[rows, kept], None if ref.alive is None else ref.alive[rows, kept]
            followed, tops = followed_particles(positions, alive), top_sets(positions, alive)
            mean, mixing = self._flat
            mean, mixing = mean.reshape(-1, 3), mixing.reshape(-1, 3, self.k)
            self._trails_basis = (mean[followed], mixing[followed], mean[tops].mean(axis=1),
                                  mixing[tops].mean(axis=1), _births(self.layer, followed))
        self._trails_key = key
        mean, mixing, top_mean, top_mixing, births = self._trails_basis
        c = self.mask * (self.weights * self.sources + self.offsets)
        paths = mean[None] + np.einsum("mdk,fk->fmd", mixing, c)
        top = top_mean + np.einsum("fdk,fk->fd", top_mixing, c)
        version = 0 if self.layer.trails is None else self.layer.trails.version + 1
        self.layer.trails = Trails(paths, top, births, version)


class ParticlePointsTrack(PointsTrack):
    """A particle motion as recorded (CPU path), as sprites."""

    def _point_layer(self, ctx, points, point_size, label):
        temperature, alive = _shown(points, (0, points.n_frames))
        self.alive = alive
        cold, hot = _range(temperature, alive)
        self.temperature = np.full((points.n_frames, points.n_points), UNKNOWN) if temperature is None \
            else np.nan_to_num(temperature, nan=cold)
        recon = ParticleReconstruction(ctx, np.zeros((points.n_points, 3)), per_frame=True)
        size = sprite_size(self.points) if point_size is None else point_size
        return ParticleLayer(recon, size, cold, hot, lifetimes(points, (0, points.n_frames)), label=label)

    def positions_of(self, t: float, every: int) -> np.ndarray:
        """World positions of every ``every``-th particle at frame ``t`` (for framing), shape (m, 3)."""
        return self._world(_lerp_rows(self.points, t)[::every], t)[:, :3]

    def set_frame(self, t: float) -> None:
        self.layer.frame = t
        if self.layer.show_trails and self.layer.trails is None:
            followed, tops = followed_particles(self.points, self.alive), top_sets(self.points, self.alive)
            self.layer.trails = Trails(self.points[:, followed], self.points[np.arange(self.n_frames)[:, None], tops]
                                       .mean(axis=1), _births(self.layer, followed))
        self.layer.recon.set_frame(frame=_lerp_rows(self._uploaded, t), temperature=_lerp_rows(self.temperature, t))
