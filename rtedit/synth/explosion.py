"""A particle explosion: an axisymmetric buoyant thermal (a mushroom cloud).

The flow is the one of a ground burst seen from far enough that the fireball
is a blob of hot gas (Rasmussen et al. 2003 revolve such axisymmetric flows
into 3D smoke; Feldman et al. 2003 carry particles through them):

- a **burst**: a point source at ``SOURCE_HEIGHT`` whose outflow decays
  fast, ``u = Q0 exp(-t / tau_b) (x - s) / (4 pi |x - s|^3)`` (regularised
  within ``SOURCE_CORE``), which blows the fireball up and pushes the dust
  on the ground outwards;
- a **vortex ring** (the thermal), whose circulation grows with a
  buoyancy that fades as the gas cools, ``dGamma/dt = B0 exp(-t / tau_cool)``,
  rising at its self-induced speed ``U = Gamma / (4 pi R) (ln(8 R / a) - 1/4)``
  and widening by entrainment, ``dR/dt = alpha U``; its core radius is
  ``a = CORE * R``. The velocity it induces is the Biot-Savart integral
  of a ring regularised with the core radius (Rosenhead-Moore), in closed
  form with complete elliptic integrals;
- the **ground** (y = 0) as a wall: the mirror images of the ring and of
  the source below it cancel the flow through it (the ring's image is what
  draws the dust in along the ground and up the axis: the stem);
- a **late cross wind** along +x, ramped in after ``wind_start`` and
  growing with height (a 1/7 power law, ``wind`` at 10 m), which carries
  the ring and the particles sideways.

The flow is axisymmetric about the ring's axis, so each frame it is
evaluated on an (r, y) grid (:func:`ring_velocity`, :func:`source_velocity`)
and the particles read it by bilinear interpolation: the cost per particle
and step is constant however fine the grid. Particles move with the flow
(tracers) by the explicit midpoint rule (second order), with as many
substeps per frame as the flow's largest strain rate asks for (many during
the burst, one or two after it).

Particles: ``1 - DUST_SHARE`` are born in the fireball (a ball of
``FIREBALL_RADIUS`` about the source, over the first ``emission`` seconds,
so within about a ring radius of the ring and carried along in its
bubble), the rest are dust lying on the ground round it at the start. Each
has a ``temperature`` (kelvin) that cools with its age and with the height
it has risen, ``T = T_air + (T0 - T_air) exp(-age / tau_cool) exp(-rise / COOL_HEIGHT)``,
and an ``age`` (seconds since birth, 0 before it). Before its birth a
particle sits where it is born (``alive`` says it is not there yet).

Deterministic for a seed; numpy and scipy only. Units are metres and
seconds, Y up, the ground is y = 0, the burst is over the origin.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import ellipe, ellipk

from rtedit.motion.point_motion import PointMotion

SOURCE_HEIGHT = 1.0      # m: the burst's centre above the ground
SOURCE_CORE = 0.5        # m: the source's regularisation radius
FIREBALL_RADIUS = 1.2    # m: particles are born within this of the source
BURST_TIME = 0.1         # s: tau_b, the burst's decay time
RING_RADIUS = 1.5        # m: the ring's radius R at t = 0
RING_HEIGHT = 2.0        # m: the ring's height at t = 0
CORE = 0.35              # the ring's core radius a as a share of R
BUBBLE = (2.0, 1.2)      # the reach of the entrainment's dilution across and along the axis, in ring radii
DUST_SHARE = 0.3         # the share of the particles that is dust on the ground
DUST_RADIUS = 6.0        # m: the dust lies within this of the axis
AIR_TEMPERATURE = 290.0  # K
FIREBALL_TEMPERATURE = 1800.0  # K: the mean at birth (hotter in the middle)
COOL_HEIGHT = 40.0       # m: the height over which a rising particle cools by e
GRID = (96, 160)         # (r, y) cells of the velocity grid
MAX_STRAIN_STEP = 0.8    # a substep's length times the flow's largest strain rate
MAX_SUBSTEPS = 48


@dataclass(frozen=True)
class Thermal:
    """The vortex ring's state at each frame (arrays of shape (n_frames,)).

    Attributes
    ----------
    time : s
    circulation : m^2/s, Gamma
    radius : m, R
    height : m, the ring's centre above the ground
    offset : m, the ring's axis along +x (the wind)
    speed : m/s, U (the self-induced rise)
    """

    time: np.ndarray
    circulation: np.ndarray
    radius: np.ndarray
    height: np.ndarray
    offset: np.ndarray
    speed: np.ndarray

    def at(self, t: float) -> tuple:
        """(circulation, radius, height, offset) at time ``t``, interpolated linearly between frames."""
        return tuple(float(np.interp(t, self.time, v)) for v in (self.circulation, self.radius, self.height,
                                                                   self.offset))


def wind_speed(t, y, wind: float, wind_start: float, ramp: float = 1.0):
    """The cross wind along +x (m/s) at time ``t`` and height ``y``: ``wind`` at 10 m, a 1/7 power
    law in height (floored at 1 m), eased in over ``ramp`` seconds from ``wind_start``."""
    s = np.clip((np.asarray(t, dtype=float) - wind_start) / ramp, 0.0, 1.0)
    s = s * s * (3.0 - 2.0 * s)
    return wind * s * (np.maximum(y, 1.0) / 10.0) ** (1.0 / 7.0)


def self_induced_speed(circulation, radius, core: float = CORE):
    """``U = Gamma / (4 pi R) (ln(8 R / a) - 1/4)`` with ``a = core * R``."""
    return np.asarray(circulation) / (4.0 * np.pi * np.asarray(radius)) * (np.log(8.0 / core) - 0.25)


def thermal(frames: int, fps: float, *, buoyancy: float, cooling: float, entrainment: float, wind: float,
            wind_start: float, circulation: float = 0.0, substeps: int = 16) -> Thermal:
    """The ring's path: ``dGamma/dt = B0 exp(-t / tau_cool)`` (in closed form), ``dy/dt = U``,
    ``dR/dt = alpha U``, ``dx/dt = wind(t, y)`` (midpoint rule, ``substeps`` per frame)."""
    t = np.arange(frames) / fps

    def gamma(tt):
        return circulation + buoyancy * cooling * (1.0 - np.exp(-tt / cooling))

    def rates(tt, r, y):
        u = self_induced_speed(gamma(tt), r)
        return entrainment * u, u, wind_speed(tt, y, wind, wind_start)

    radius, height, offset = np.empty(frames), np.empty(frames), np.empty(frames)
    r, y, x = RING_RADIUS, RING_HEIGHT, 0.0
    h = 1.0 / (fps * substeps)
    for f in range(frames):
        radius[f], height[f], offset[f] = r, y, x
        for s in range(substeps):
            tt = t[f] + s * h
            dr, dy, dx = rates(tt, r, y)
            dr, dy, dx = rates(tt + 0.5 * h, r + 0.5 * h * dr, y + 0.5 * h * dy)
            r, y, x = r + h * dr, y + h * dy, x + h * dx
    g = gamma(t)
    return Thermal(t, g, radius, height, offset, self_induced_speed(g, radius))


def ring_velocity(r, y, radius: float, height: float, circulation: float, core: float):
    """The velocity ``(u_r, u_y)`` a vortex ring induces at ``(r, y)`` (any matching shapes).

    The Biot-Savart integral round a ring of ``radius`` at ``height`` with the
    Rosenhead-Moore kernel ``1 / (|d|^2 + core^2)^(3/2)``, in closed form:
    with ``A = r^2 + R^2 + dy^2 + core^2``, ``B = 2 r R``, ``m = 2B / (A + B)``,
    ``I1 = 4 E(m) / ((A - B) sqrt(A + B))`` and ``I2 = (A I1 - 4 K(m) / sqrt(A + B)) / B``
    (the integrals of ``1`` and ``cos phi`` over ``(A - B cos phi)^(3/2)``),
    ``u_r = Gamma R dy I2 / (4 pi)`` and ``u_y = Gamma (R^2 I1 - R r I2) / (4 pi)``.
    A positive circulation blows up through the ring.
    """
    r = np.asarray(r, dtype=float)
    dy = np.asarray(y, dtype=float) - height
    a = r * r + radius * radius + dy * dy + core * core
    b = 2.0 * r * radius
    s = np.sqrt(a + b)
    m = 2.0 * b / (a + b)
    i1 = 4.0 * ellipe(m) / ((a - b) * s)
    near_axis = b < 1e-6 * a
    # on the axis cos(phi) integrates to zero; off it, the closed form
    i2 = np.where(near_axis, 0.0, (a * i1 - 4.0 * ellipk(m) / s) / np.where(near_axis, 1.0, b))
    k = circulation / (4.0 * np.pi)
    return k * radius * dy * i2, k * (radius * radius * i1 - radius * r * i2)


def source_velocity(r, y, height: float, strength: float, core: float = SOURCE_CORE):
    """The outflow ``(u_r, u_y)`` of a point source of ``strength`` (m^3/s) on the axis at ``height``,
    regularised within ``core``: ``Q d / (4 pi (|d|^2 + core^2)^(3/2))``."""
    dy = np.asarray(y, dtype=float) - height
    k = strength / (4.0 * np.pi) / (np.asarray(r) ** 2 + dy * dy + core * core) ** 1.5
    return k * r, k * dy


def ground_field(r, y, ring: tuple | None, source: float, core: float):
    """The flow above a wall at y = 0: ring ``(radius, height, circulation)`` (or None) and a source of
    ``source`` m^3/s at :data:`SOURCE_HEIGHT`, with their mirror images below the ground
    (the image ring turns the other way). Returns ``(u_r, u_y)``."""
    ur, uy = np.zeros(np.shape(r)), np.zeros(np.shape(r))
    if ring is not None:
        radius, height, gamma = ring
        ur1, uy1 = ring_velocity(r, y, radius, height, gamma, core)
        ur2, uy2 = ring_velocity(r, y, radius, -height, -gamma, core)
        ur, uy = ur1 + ur2, uy1 + uy2
    if source:
        for h in (SOURCE_HEIGHT, -SOURCE_HEIGHT):
            sr, sy = source_velocity(r, y, h, source)
            ur, uy = ur + sr, uy + sy
    return ur, uy


class _Grid:
    """An axisymmetric velocity field on a uniform (r, y) grid, read by bilinear interpolation.

    A field is held as the bilinear coefficients of each cell, ``(f00, f01 - f00,
    f10 - f00, f11 - f01 - f10 + f00)`` of ``u_r + i u_y`` (complex64): one gather per
    particle, and fields add as their coefficients do.
    """

    def __init__(self, r_max: float, y_max: float, shape: tuple = GRID):
        self.nr, self.ny = shape
        self.dr, self.dy = r_max / (self.nr - 1), y_max / (self.ny - 1)
        self.r_axis = np.arange(self.nr) * self.dr
        self.y_axis = np.arange(self.ny) * self.dy
        self.r, self.y = np.meshgrid(self.r_axis, self.y_axis)  # (ny, nr)

    def coefficients(self, ur: np.ndarray, uy: np.ndarray) -> np.ndarray:
        """The cells' coefficients, shape (4, cells), complex64."""
        f = ur + 1j * uy
        c = np.zeros((4, self.ny, self.nr), np.complex128)
        c[0] = f
        c[1, :, :-1] = f[:, 1:] - f[:, :-1]
        c[2, :-1] = f[1:] - f[:-1]
        c[3, :-1, :-1] = f[1:, 1:] - f[1:, :-1] - f[:-1, 1:] + f[:-1, :-1]
        return c.reshape(4, -1).astype(np.complex64)

    def strain(self, c: np.ndarray) -> float:
        """The largest velocity gradient (1/s) on the grid."""
        return float(max(np.abs(c[1]).max() / self.dr, np.abs(c[2]).max() / self.dy))

    def locate(self, r: np.ndarray, y: np.ndarray) -> tuple:
        """Cell index (int32) and the weights within it (float32); points outside read the edge."""
        fr = r * np.float32(1.0 / self.dr)
        np.minimum(fr, np.float32(self.nr - 1.001), out=fr)
        fy = y * np.float32(1.0 / self.dy)
        np.maximum(fy, np.float32(0.0), out=fy)
        np.minimum(fy, np.float32(self.ny - 1.001), out=fy)
        i = fr.astype(np.int32)
        j = fy.astype(np.int32)
        fr -= i.astype(np.float32)
        fy -= j.astype(np.float32)
        k = j * np.int32(self.nr)
        k += i
        return k, j, fr, fy

    @staticmethod
    def sample(c: np.ndarray, k: np.ndarray, wr: np.ndarray, wy: np.ndarray) -> np.ndarray:
        """``u_r + i u_y`` at the located points: ``c0 + wr c1 + wy (c2 + wr c3)``."""
        u = c[3].take(k)
        u *= wr
        u += c[2].take(k)
        u *= wy
        b = c[1].take(k)
        b *= wr
        u += b
        u += c[0].take(k)
        return u


def expansion_velocity(r, y, radius: float, height: float, rate: float):
    """The thermal's dilution by entrainment: ``(u_r, u_y) = rate * d * w`` from the ring's centre,
    ``d = (r, y - height)``, over the ring's bubble (``w = 1 / (1 + q^4)``,
    ``q = (r / (BUBBLE[0] R))^2 + (dy / (BUBBLE[1] R))^2``): as the ring widens at
    ``rate = (dR/dt) / R`` the particles carried in its bubble spread with it, so that in the
    ring's frame, scaled by R, they keep circulating (without it they would all be drawn onto
    one closed streamline)."""
    dy = np.asarray(y, dtype=float) - height
    q = (np.asarray(r) / (BUBBLE[0] * radius)) ** 2 + (dy / (BUBBLE[1] * radius)) ** 2
    w = rate / (1.0 + q ** 4)
    return w * r, w * dy


def explosion(particles: int = 50_000, *, frames: int = 120, fps: float = 33.0, seed: int = 0,
              burst: float = 600.0, buoyancy: float = 160.0, cooling: float = 1.5,
              entrainment: float = 0.25, wind: float = 4.0, wind_start: float = 1.8,
              emission: float = 0.2) -> PointMotion:
    """The particles of a mushroom-cloud explosion (see the module's notes for the flow).

    Parameters
    ----------
    particles, frames : int
    fps : float
        The paper's explosion ran at 33 fps (120 frames: 3.6 s).
    seed : int
        The same seed (and parameters) gives the same particles, bit for bit;
        particle ``i`` keeps identity ``i`` under any parameters, so two
        explosions with the same count and seed correspond particle by particle.
    burst : float
        ``Q0``, the source's outflow at t = 0 (m^3/s); it decays in
        :data:`BURST_TIME`, so the burst blows up about ``Q0 tau_b`` m^3.
    buoyancy : float
        ``B0``, the rate (m^2/s^2) at which the ring's circulation grows at t = 0.
    cooling : float
        ``tau_cool`` (s): buoyancy fades and particles cool with it.
    entrainment : float
        ``alpha``: the ring widens by ``alpha`` metres per metre it rises.
    wind : float
        Cross wind along +x at 10 m (m/s).
    wind_start : float
        When the wind starts (s); it eases in over one second.
    emission : float
        The fireball's particles are born over the first ``emission`` seconds
        (0: all at frame 0).

    Returns
    -------
    PointMotion
        ``kind="particles"``, units m, with ``attributes`` ``temperature``
        (K) and ``age`` (s), ``ids`` 0..n-1 and, when ``emission`` spans
        frames, ``alive`` (false before a particle's birth frame).
    """
    particles, frames = int(particles), int(frames)
    if particles < 1 or frames < 1:
        raise ValueError(f"an explosion needs at least one particle and one frame, not {particles} and {frames}")
    if not (fps > 0 and burst >= 0 and cooling > 0 and entrainment >= 0 and emission >= 0):
        raise ValueError("fps and cooling must be positive; burst, entrainment and emission not negative")
    rng = np.random.default_rng(seed)
    dt = 1.0 / fps
    ring = thermal(frames, fps, buoyancy=buoyancy, cooling=cooling, entrainment=entrainment, wind=wind,
                   wind_start=wind_start)

    # Birth: dust at frame 0 on the ground, the fireball's particles over the emission frames.
    n_dust = int(round(DUST_SHARE * particles))
    n_fire = particles - n_dust
    n_emit = max(1, min(frames, int(round(emission * fps))))
    birth = np.concatenate([np.zeros(n_dust, np.intp), np.sort(rng.integers(0, n_emit, n_fire))])
    start = np.empty((particles, 3))
    rho = DUST_RADIUS * np.sqrt(rng.uniform(0.02, 1.0, n_dust))
    phi = rng.uniform(0.0, 2.0 * np.pi, n_dust)
    start[:n_dust] = np.c_[rho * np.cos(phi), rng.uniform(0.0, 0.25, n_dust), rho * np.sin(phi)]
    d = rng.normal(size=(n_fire, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    depth = rng.uniform(0.0, 1.0, n_fire) ** (1.0 / 3.0)  # uniform in the ball
    start[n_dust:] = d * (FIREBALL_RADIUS * depth)[:, None] + [0.0, SOURCE_HEIGHT, 0.0]
    start[:, 1] = np.abs(start[:, 1])
    t0 = np.empty(particles)
    t0[:n_dust] = AIR_TEMPERATURE + rng.uniform(0.0, 60.0, n_dust)
    t0[n_dust:] = AIR_TEMPERATURE + (FIREBALL_TEMPERATURE - AIR_TEMPERATURE) * (1.25 - 0.5 * depth) \
        * rng.uniform(0.85, 1.15, n_fire)

    out = np.empty((frames, particles, 3))
    pos = np.ascontiguousarray(start.T, dtype=np.float32)  # (3, n): x, y, z rows
    born = np.searchsorted(birth, np.arange(frames), side="right")  # particles born by each frame
    heights = np.empty((frames, particles), np.float32)
    grid = extent = c_b = c_unit = None
    for f in range(frames):
        for axis in range(3):  # column by column: a third of the time of out[f] = pos.T
            out[f, :, axis] = pos[axis]
        heights[f] = pos[1]
        if f == frames - 1:
            break
        n = born[f]
        if n == 0:  # nothing born yet
            continue
        x, y, z = pos[0, :n], pos[1, :n], pos[2, :n]  # views: the born particles, advanced in place
        t_a, t_b = f * dt, (f + 1) * dt
        g_a, r_a, y_a, x_a = ring.at(t_a)
        g_b, r_b, y_b, x_b = ring.at(t_b)
        need = (1.25 * max(float(np.hypot(x - x_a, z).max()), (1.0 + 3 * CORE) * r_b) + 1.0,
                1.25 * max(float(y.max()), y_b + 3 * CORE * r_b) + 1.0)
        # the grid covers the particles with room to spare and is kept while it does (its field at the end
        # of one frame is the next one's at the start), and made anew when they outgrow it or shrink into
        # a corner of it
        if grid is None or any(n > e or n < 0.5 * e for n, e in zip(need, extent)):
            extent = (1.2 * need[0], 1.2 * need[1])
            grid = _Grid(*extent)
            c_b, c_unit = None, None

        def ring_field(g, r, h):
            rate = entrainment * float(self_induced_speed(g, r)) / r
            ur, uy = ground_field(grid.r, grid.y, (r, h, g), 0.0, CORE * r)
            er, ey = expansion_velocity(grid.r, grid.y, r, h, rate)
            return grid.coefficients(ur + er, uy + ey)

        c_a = c_b if c_b is not None else ring_field(g_a, r_a, y_a)
        c_b = ring_field(g_b, r_b, y_b)
        c_s = None
        if burst * np.exp(-t_a / BURST_TIME) > 1e-3:
            if c_unit is None:
                c_unit = grid.coefficients(*ground_field(grid.r, grid.y, None, 1.0, 1.0))
            c_s = c_unit

        def flow(tt):
            s = (tt - t_a) / dt
            c = np.float32(1.0 - s) * c_a + np.float32(s) * c_b
            if c_s is not None:
                c += np.float32(burst * np.exp(-tt / BURST_TIME)) * c_s
            w = wind_speed(tt, grid.y_axis, wind, wind_start)
            return c, np.float32((1.0 - s) * x_a + s * x_b), (w.astype(np.float32) if w.any() else None)

        strain = max(grid.strain(flow(t_a)[0]), grid.strain(flow(t_b)[0]))
        steps = int(np.clip(np.ceil(dt * strain / MAX_STRAIN_STEP), 1, MAX_SUBSTEPS))
        h = dt / steps

        def velocity(x, y, z, tt):
            c, axis_x, w = flow(tt)
            dx = x - axis_x
            rr = np.sqrt(dx * dx + z * z)
            k, j, wr, wy = grid.locate(rr, y)
            u = grid.sample(c, k, wr, wy)
            radial = u.real / np.maximum(rr, np.float32(1e-6))
            vx = radial * dx
            if w is not None:
                w0 = w[j]
                vx += w0 + wy * (w[np.minimum(j + 1, grid.ny - 1)] - w0)
            return vx, u.imag, radial * z

        for s in range(steps):
            tt = t_a + s * h
            vx, vy, vz = velocity(x, y, z, tt)
            half = np.float32(0.5 * h)
            vx, vy, vz = velocity(x + half * vx, y + half * vy, z + half * vz, tt + 0.5 * h)
            hh = np.float32(h)
            x += hh * vx
            y += hh * vy
            z += hh * vz
            np.maximum(y, 0.0, out=y)  # the ground: the images keep the flow off it; this keeps the
            # last fraction of a step from crossing it

    # float32, as the attributes are kept
    age = np.maximum(np.arange(frames, dtype=np.float32)[:, None] - birth.astype(np.float32), 0.0) \
        * np.float32(dt)
    temperature = heights
    temperature -= start[:, 1].astype(np.float32)  # the rise
    np.maximum(temperature, 0.0, out=temperature)
    temperature *= np.float32(-1.0 / COOL_HEIGHT)
    temperature -= age * np.float32(1.0 / cooling)
    np.exp(temperature, out=temperature)
    temperature *= (t0 - AIR_TEMPERATURE).astype(np.float32)
    temperature += np.float32(AIR_TEMPERATURE)
    alive = birth[None, :] <= np.arange(frames)[:, None] if n_emit > 1 else None
    for a in (out, age, temperature):
        a.setflags(write=False)  # read-only: PointMotion keeps them without a copy
    return PointMotion(out, fps, None, {}, "m", "particles",
                       attributes={"temperature": temperature, "age": age}, alive=alive)


def plume_shape(points: PointMotion | np.ndarray, frame: int | None = None, alive=None) -> dict:
    """The mushroom's figures at one frame: the top, the cap's and the stem's radius.

    Heights are above the ground; ``top`` is the 98th percentile of the
    particles' heights. The cap is the particles in the top fifth of that
    height (``y >= 0.8 top``), the stem those between 30 % and 55 % of it;
    each band's radius is the 90th percentile of its particles' horizontal
    distance from the band's own axis (the median of their horizontal
    positions, so a plume the wind leans still measures round its axis).

    Parameters
    ----------
    points : PointMotion, or ndarray of shape (n_points, 3) (one frame)
    frame : int
        Required with a PointMotion.
    alive : ndarray of shape (n_points,) of bool, optional
        With an array: which particles exist (a PointMotion says it itself).

    Returns
    -------
    dict
        ``top``, ``cap_radius``, ``stem_radius``, ``ratio`` (cap over stem;
        ``inf`` for an empty stem), ``cap_count``, ``stem_count``,
        ``centroid`` (x, y, z of the existing particles).
    """
    if isinstance(points, PointMotion):
        pos = points.positions[frame]
        alive = points.alive_mask[frame]
    else:
        pos = np.asarray(points, dtype=float)
    if alive is not None:
        pos = pos[np.asarray(alive, dtype=bool)]
    y = pos[:, 1]
    top = float(np.percentile(y, 98))

    def radius(sel):
        band = pos[sel]
        if len(band) == 0:
            return 0.0
        axis = np.median(band[:, [0, 2]], axis=0)
        return float(np.percentile(np.hypot(band[:, 0] - axis[0], band[:, 2] - axis[1]), 90))

    cap = y >= 0.8 * top
    stem = (y >= 0.3 * top) & (y <= 0.55 * top)
    cap_r, stem_r = radius(cap), radius(stem)
    return {"top": top, "cap_radius": cap_r, "stem_radius": stem_r,
            "ratio": cap_r / stem_r if stem_r > 0 else float("inf"),
            "cap_count": int(cap.sum()), "stem_count": int(stem.sum()),
            "centroid": tuple(float(v) for v in pos.mean(axis=0))}
