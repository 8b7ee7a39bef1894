"""A procedural particle explosion: a burst that rises, spreads and folds over.

Particles leave a compact cluster with random outward velocities and a
buoyant lift that fades; drag slows them and a toroidal swirl rolls the top
outwards and down (the mushroom). Deterministic for a seed. Units are
metres, Y up; the ground is y = 0.
"""

from __future__ import annotations

import numpy as np

from rtedit.motion.point_motion import PointMotion


def explosion(n_particles: int = 2000, *, frames: int = 100, fps: float = 33.0, seed: int = 0,
              lift: float = 9.0, burst: float = 6.0, drag: float = 1.2, swirl: float = 1.5) -> PointMotion:
    """Particle positions of an explosion.

    Parameters
    ----------
    n_particles, frames : int
    fps : float
        The paper's explosion ran at 33 fps.
    lift : float
        Initial buoyant acceleration (m/s^2), fading over about a second.
    burst : float
        Spread of the initial outward speed (m/s).
    drag : float
        Linear drag (1/s).
    swirl : float
        Strength of the roll that folds the top outwards and down.
    """
    rng = np.random.default_rng(seed)
    direction = rng.normal(size=(n_particles, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    direction[:, 1] = np.abs(direction[:, 1])
    speed = burst * rng.gamma(2.0, 0.5, size=n_particles)
    pos = rng.normal(scale=0.15, size=(n_particles, 3)) + [0.0, 0.2, 0.0]
    vel = direction * speed[:, None]
    buoyancy = lift * rng.uniform(0.6, 1.4, size=n_particles)
    dt = 1.0 / fps
    out = np.empty((frames, n_particles, 3))
    for f in range(frames):
        out[f] = pos
        t = f * dt
        radial = pos * np.array([1.0, 0.0, 1.0])
        r = np.linalg.norm(radial, axis=1, keepdims=True) + 1e-6
        height = pos[:, 1:2]
        top = np.clip((height - height.mean()) / (height.std() + 1e-6), -2, 2)
        roll = swirl * np.tanh(top) * np.exp(-t / 3.0)
        acc = np.zeros_like(pos)
        acc[:, 1] = buoyancy * np.exp(-t / 1.0) - 9.81 * 0.15
        acc += (radial / r) * roll
        acc[:, 1:2] -= np.abs(roll) * 0.3 * (top > 0)
        vel = vel + dt * (acc - drag * vel)
        pos = pos + dt * vel
        pos[:, 1] = np.maximum(pos[:, 1], 0.0)
    return PointMotion(out, fps, None, {}, "m", "particles")
