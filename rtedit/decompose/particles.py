"""Particle motions as one feature matrix: one simulation, or several of the same particles joined.

The paper (7.3) could not join two explosions: "particles between two
different motion sets cannot be correlated" (the registration problem).
Particles that share identities do correspond, though: two runs of one
simulation from the same emitter and seed, with other parameters (say the
buoyancy), hold the same particles, each with its own ``id``. Such motions
join as marker takes of the same markers do: the other motions' particles
are put in the base's order by id, their frames are stacked, and a
component that differs between them (the style score) says how one
explosion differs from the other. Motions whose particles do not
correspond (other counts, other ids) are refused, saying why.

Columns are ``x y z`` per particle (the markers' layout), then, for each
attribute decomposed with the positions (``temperature``; the paper's future
work: "decomposing both the particle position data and the density"), one
column per particle, multiplied by :attr:`ParticleData.attribute_scales`
so that an attribute column has the variance of a position column on
average (kelvin and metres weigh alike whatever their units): the
components then carry the attribute with the motion, and an edited
explosion's colours follow its particles.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rtedit.decompose.features import FeatureData, fill_gaps
from rtedit.errors import MotionError
from rtedit.motion.point_motion import PointMotion


def is_particles(data) -> bool:
    return isinstance(data, PointMotion) and data.kind == "particles"


REGISTRATION = ("the paper's registration problem: particles of two simulations correspond only when they share "
                "identities, the same emitter and seed")


def corresponding(base: PointMotion, other: PointMotion, name: str, base_name: str,
                  what: str = "the explosions cannot be joined") -> PointMotion:
    """``other`` with its particles in ``base``'s order (matched by id); one line saying why when they do not match."""
    if np.array_equal(other.ids, base.ids):
        return _born_alike(other, base, name, base_name, what)
    if other.n_points != base.n_points:
        raise MotionError(f"{name} has {other.n_points} particles, {base_name} {base.n_points}: these particles do "
                          f"not correspond, so {what} ({REGISTRATION})")
    order = np.argsort(other.ids, kind="stable")
    where = np.searchsorted(other.ids[order], base.ids)
    where = np.minimum(where, base.n_points - 1)
    found = other.ids[order][where] == base.ids
    if not found.all():
        missing = int(np.argmin(found))
        strangers = int((~found).sum())
        raise MotionError(f"{name} has no particle with id {int(base.ids[missing])} of {base_name} ({strangers} of "
                          f"{base.n_points} ids differ): these particles do not correspond, so {what} "
                          f"({REGISTRATION})")
    idx = order[where]
    return _born_alike(_taken(other, idx, base), base, name, base_name, what)


def _same_units(base: PointMotion, other: PointMotion, name: str, base_name: str) -> None:
    if "unknown" not in (other.units, base.units) and other.units != base.units:
        raise MotionError(f"{name} is in {other.units}, {base_name} in {base.units}: convert one first")


BIRTH_TOLERANCE = 0.05
"""How far apart (median, as a share of the base's spread of birth places) particles of one id may be born."""


def _birth_places(motion: PointMotion) -> np.ndarray:
    """(n_particles, 3): where each particle is in the first frame it exists in."""
    birth, _ = motion.lifetimes()
    return motion.positions[np.maximum(birth, 0), np.arange(motion.n_points)]


def _born_alike(other: PointMotion, base: PointMotion, name: str, base_name: str, what: str) -> PointMotion:
    """``other`` when its particles are born where ``base``'s of the same ids are (one emitter and seed);
    ids alone do not make particles correspond (two seeds number their particles alike)."""
    here, there = _birth_places(base), _birth_places(other)
    ok = np.isfinite(here).all(axis=1) & np.isfinite(there).all(axis=1)
    if not ok.any():
        return other
    spread = float(np.linalg.norm(here[ok].std(axis=0)))
    apart = float(np.median(np.linalg.norm(here[ok] - there[ok], axis=1)))
    scale = spread or float(np.abs(here[ok]).max()) or 1.0  # a point emitter: no spread, its distance from 0
    if apart > BIRTH_TOLERANCE * scale:
        raise MotionError(f"{name}'s particles are born elsewhere than {base_name}'s of the same ids (a median "
                          f"{apart:.3g} apart, {100 * apart / scale:.0f} % of the spread of their birth places): "
                          f"another emitter or seed, so these particles do not correspond and {what} "
                          f"({REGISTRATION})")
    return other


def _taken(motion: PointMotion, idx: np.ndarray, base: PointMotion) -> PointMotion:
    return replace(motion, positions=motion.positions[:, idx], names=base.names, regions=base.regions, ids=base.ids,
                   attributes={k: v[:, idx] for k, v in motion.attributes.items()},
                   alive=None if motion.alive is None else motion.alive[:, idx])


def _frames(motion: PointMotion, start: int, stop: int) -> PointMotion:
    if (start, stop) == (0, motion.n_frames):
        return motion
    return replace(motion, positions=motion.positions[start:stop],
                   attributes={k: v[start:stop] for k, v in motion.attributes.items()},
                   alive=None if motion.alive is None else motion.alive[start:stop])


def _resampled(motion: PointMotion, fps: float) -> PointMotion:
    """Linear in time; a particle exists in a new frame when it exists in both frames around it."""
    n = int(np.floor(motion.duration * fps + 1e-9)) + 1
    t = np.arange(n) * motion.fps / fps
    i0 = np.minimum(np.floor(t).astype(int), motion.n_frames - 1)
    i1 = np.minimum(i0 + 1, motion.n_frames - 1)
    w = t - i0

    def lerp(a):
        wa = w.reshape((-1,) + (1,) * (a.ndim - 1))
        return (1 - wa) * a[i0] + wa * a[i1]
    alive = None if motion.alive is None else motion.alive[i0] & motion.alive[i1]
    return replace(motion, positions=lerp(motion.positions), fps=fps,
                   attributes={k: lerp(v.astype(np.float64)) for k, v in motion.attributes.items()}, alive=alive)


@dataclass(frozen=True, eq=False)
class ParticleData(FeatureData):
    """Particle motions of the same particles as one ``markers`` feature matrix.

    Attributes
    ----------
    motions : tuple of PointMotion
        Each joined motion as it went in (its particles in the base's order,
        its frames cut and resampled), in the order of ``frame_ranges``.
    attribute_names : tuple of str
        The attributes decomposed with the positions, after the ``3 n``
        position columns, ``n`` columns each.
    attribute_scales : tuple of float
        The factor each attribute's values were multiplied by in ``x``.
    """

    motions: tuple = ()
    attribute_names: tuple = ()
    attribute_scales: tuple = ()

    @property
    def n_particles(self) -> int:
        return self.motions[0].n_points

    def split(self, x: np.ndarray) -> tuple[np.ndarray, dict]:
        """Positions (frames, particles, 3) and the decomposed attributes (frames, particles) of rows of ``x``."""
        x = np.asarray(x)
        p = self.n_particles
        positions = x[:, :3 * p].reshape(x.shape[0], p, 3)
        attributes = {name: x[:, 3 * p + j * p:3 * p + (j + 1) * p] / s
                      for j, (name, s) in enumerate(zip(self.attribute_names, self.attribute_scales))}
        return positions, attributes

    def positions(self, x: np.ndarray) -> np.ndarray:
        return self.split(x)[0]

    def decode(self, x: np.ndarray):
        x = np.asarray(x, dtype=np.float64)
        if x.shape[0] != self.reference.n_frames:
            raise MotionError(f"{x.shape[0]} frames to decode against a reference of {self.reference.n_frames}")
        return _with(self.reference, *self.split(x))

    def clip_motion(self, rows: np.ndarray, clip: int) -> PointMotion:
        """Rows of joined clip ``clip`` as that motion: its ids, alive mask and undecomposed attributes kept."""
        motion = self.motions[clip]
        if rows.shape[0] != motion.n_frames:
            raise MotionError(f"{rows.shape[0]} frames for clip {clip + 1} of {motion.n_frames}")
        return _with(motion, *self.split(rows))


def _with(motion: PointMotion, positions: np.ndarray, attributes: dict) -> PointMotion:
    return replace(motion, positions=positions, attributes={**motion.attributes, **attributes})


def projectable(fd: "ParticleData", motion: PointMotion, name: str = "the motion") -> "ParticleData":
    """``motion`` as the columns of ``fd`` (its particles in the model's order, its attributes at the model's
    scales), for projecting into a model of particles."""
    if not is_particles(motion):
        raise MotionError(f"{name} holds {motion.kind}, not particles: it cannot be projected into a model of "
                          "particles")
    _same_units(fd.motions[0], motion, name, "the model's")
    motion = corresponding(fd.motions[0], motion, name, "the model's", "it cannot be projected into the model")
    return join_particles([motion], names=("projected",), resample=False, attributes=fd.attribute_names,
                          scales=fd.attribute_scales)


def attribute_scale(position_columns: np.ndarray, values: np.ndarray) -> float:
    """The factor that gives an attribute's columns the mean variance of the position columns (1 for a constant)."""
    var_pos = float(np.mean(np.var(position_columns, axis=0)))
    var_att = float(np.mean(np.var(values, axis=0)))
    if var_att <= 1e-300 or var_pos <= 1e-300:
        return 1.0
    return float(np.sqrt(var_pos / var_att))


def join_particles(motions, *, names: tuple | None = None, ranges=None, resample: bool = True,
                   attributes: tuple = (), scales: tuple | None = None) -> ParticleData:
    """Stack particle motions of the same particles into one feature matrix.

    Parameters
    ----------
    motions : sequence of PointMotion
        Particles (``kind="particles"``); the first is the base.
    names : tuple of str, optional
        One per motion (for messages and figures).
    ranges : list of (start, stop) or None, optional
        Frames of each motion to use.
    resample : bool
        Resample motions at another frame rate to the base's (linear).
    attributes : tuple of str
        Per-particle attributes to decompose with the positions
        (``temperature``); every motion must have them.
    scales : tuple of float, optional
        The factor of each attribute (a model's, for projecting into it);
        default :func:`attribute_scale` of the joined data.

    Raises
    ------
    MotionError
        Particles that do not correspond (other counts or ids: the
        registration problem), other units, an attribute a motion lacks, a
        range outside its motion.
    """
    motions = list(motions)
    if not motions:
        raise MotionError("nothing to join")
    names = tuple(names) if names else tuple(f"input {i + 1}" for i in range(len(motions)))
    ranges = list(ranges) if ranges is not None else []
    ranges += [None] * (len(motions) - len(ranges))
    attributes = tuple(attributes)
    base = motions[0]
    used = []
    for k, (m, frames, name) in enumerate(zip(motions, ranges, names)):
        if not is_particles(m):
            raise MotionError(f"{name} holds {m.kind}, not particles: particles join only with particles")
        if k:
            _same_units(base, m, name, names[0])
            m = corresponding(base, m, name, names[0])
        for a in attributes:
            if a not in m.attributes:
                have = ", ".join(m.attributes) or "none"
                raise MotionError(f"{name} has no particle attribute {a!r} (it has {have})")
        start, stop = (0, m.n_frames) if frames is None else (int(frames[0]), int(frames[1]))
        if not 0 <= start < stop <= m.n_frames:
            raise MotionError(f"{name}: frame range {start}:{stop} is outside its 0:{m.n_frames}")
        m = _frames(m, start, stop)
        if abs(m.fps - base.fps) > 1e-9 * base.fps:
            if not resample:
                raise MotionError(f"{name} is at {m.fps:g} fps, {names[0]} at {base.fps:g}: resampling is off")
            m = _resampled(m, base.fps)
        if m.n_frames < 2:
            raise MotionError(f"{name}: need at least two frames")
        pos = fill_gaps(m.positions)
        used.append(m if pos is m.positions else replace(m, positions=pos))
    n_frames = [m.n_frames for m in used]
    bounds = np.cumsum([0] + n_frames)
    frame_ranges = tuple((int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:]))
    if len(used) == 1 and not attributes:
        x = used[0].positions.reshape(n_frames[0], -1)  # a view: no copy of a large simulation
        reference = used[0]
    else:
        pos = np.concatenate([m.positions for m in used]) if len(used) > 1 else used[0].positions
        flat = pos.reshape(pos.shape[0], -1)
        columns, given = [flat], []
        for a in attributes:
            values = np.concatenate([m.attributes[a] for m in used]).astype(np.float64)
            given.append(attribute_scale(flat, values) if scales is None else float(scales[len(given)]))
            columns.append(values * given[-1])
        x = np.concatenate(columns, axis=1) if attributes else flat
        reference = used[0] if len(used) == 1 else replace(
            used[0], positions=pos,
            attributes={k: np.concatenate([m.attributes[k] for m in used]) for k in used[0].attributes
                        if all(k in m.attributes for m in used)},
            alive=None if all(m.alive is None for m in used) else np.concatenate([m.alive_mask for m in used]))
        return ParticleData(x, "markers", reference, frame_ranges, names, (), motions=tuple(used),
                            attribute_names=attributes, attribute_scales=tuple(given))
    return ParticleData(x, "markers", reference, frame_ranges, names, (), motions=tuple(used))
