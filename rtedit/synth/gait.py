"""Procedural, looping walk, run and sneak on the built-in skeleton.

The gait is built the way a viewer judges it: each foot is planted on the
ground for the stance part of its cycle and swept forward on a minimum-jerk
curve during swing, highest early in the swing; the pelvis moves at constant
speed, at the highest height both stance legs can reach minus the style's
crouch, with a bob;
legs are solved by two-bone IK (knees forward), so planted feet do not
slide and bone lengths never change. Trunk lean, arm swing and elbow bend
come from the style's parameters. A clip holds whole cycles, so it loops.

Axes: Y up, walking along +Z, the ground at y = 0; units are the built-in
skeleton's (CMU-like, about 0.0564 m).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rtedit.motion import quaternion as quat
from rtedit.motion.motion import Motion
from rtedit.synth.skeleton import ANKLE_HEIGHT, HIP_DROP, HIP_HALF_WIDTH, SHANK, THIGH, cmu_like_skeleton

X_AXIS = np.array([1.0, 0.0, 0.0])
Y_AXIS = np.array([0.0, 1.0, 0.0])
Z_AXIS = np.array([0.0, 0.0, 1.0])
REACH = 0.985  # stance legs never straighten beyond this share of their length


@dataclass(frozen=True)
class GaitParams:
    """The knobs of a gait.

    Parameters
    ----------
    cadence : float
        Steps per minute (two steps make one cycle).
    stride : float
        Distance travelled per cycle, skeleton units.
    duty : float
        Share of a cycle each foot is on the ground; below 0.5 there is a
        flight phase (running).
    crouch : float
        How far the pelvis sits below the highest height the legs reach.
    bob : float
        Vertical pelvis motion: positive peaks at mid-stance (walking),
        negative dips there (running).
    trunk_lean : float
        Forward lean of pelvis and spine, degrees.
    arm_swing : float
        Shoulder swing amplitude, degrees.
    elbow : float
        Mean elbow flexion, degrees.
    foot_lift : float
        Swing foot clearance, units.
    pelvis_turn : float
        Pelvis yaw amplitude, degrees.
    arm_spread : float
        Arms held away from the body, degrees.
    """

    cadence: float
    stride: float
    duty: float
    crouch: float
    bob: float
    trunk_lean: float
    arm_swing: float
    elbow: float
    foot_lift: float
    pelvis_turn: float = 5.0
    arm_spread: float = 10.0


STYLES = {
    "walk": GaitParams(cadence=110, stride=20.0, duty=0.6, crouch=0.0, bob=0.8, trunk_lean=3.0,
                       arm_swing=22.0, elbow=20.0, foot_lift=1.2),
    "run": GaitParams(cadence=165, stride=36.0, duty=0.36, crouch=0.6, bob=-0.9, trunk_lean=9.0,
                      arm_swing=30.0, elbow=80.0, foot_lift=3.0, pelvis_turn=7.0),
    "sneak": GaitParams(cadence=80, stride=12.0, duty=0.7, crouch=1.3, bob=0.3, trunk_lean=30.0,
                        arm_swing=8.0, elbow=55.0, foot_lift=1.6, pelvis_turn=3.0, arm_spread=18.0),
}


def _vary(p: GaitParams, rng: np.random.Generator) -> GaitParams:
    """Small, seed-determined variation of a style (a few percent)."""
    g = rng.normal(size=6)
    return replace(p, cadence=p.cadence * (1 + 0.03 * g[0]), stride=p.stride * (1 + 0.03 * g[1]),
                   trunk_lean=p.trunk_lean + 1.0 * g[2], arm_swing=p.arm_swing * (1 + 0.05 * g[3]),
                   elbow=p.elbow + 2.0 * g[4], foot_lift=p.foot_lift * (1 + 0.05 * g[5]))


def _min_jerk(s: np.ndarray) -> np.ndarray:
    return s ** 3 * (10 - 15 * s + 6 * s ** 2)


def _swing_lift(s: np.ndarray) -> np.ndarray:
    """Height of the swing foot over its swing, as a share of the style's ``foot_lift``.

    After toe-off the knee flexes and the foot rises fast to its highest
    point, 30 % into the swing; the leg then extends and the foot skims
    low towards heel strike, still clear of the ground while it moves (a
    bump a tenth as high that vanishes only at landing). A bump centred
    in the swing, as ``sin(pi s) ** 2``, makes the feet's height difference
    a near sinusoid a quarter cycle from their fore-aft difference: a sine
    and cosine pair, a circle once whitened, which no ICA can separate
    (FastICA on the joined walk and sneak then did not converge).

    Parameters
    ----------
    s : ndarray of shape (n_frames,)
        Share of the swing done, in [0, 1].

    Returns
    -------
    ndarray of shape (n_frames,)
        0 at lift-off and landing, about 1 at the peak.
    """
    rise, fall = 3.0, 7.0
    peak = rise / (rise + fall)
    bump = (s / peak) ** rise * ((1 - s) / (1 - peak)) ** fall
    return 0.9 * bump + 0.1 * 16.0 * s ** 2 * (1 - s) ** 2


def _foot_track(t: np.ndarray, period: float, speed: float, p: GaitParams, offset: float, side: float):
    """Ankle position, foot pitch (radians, toes up) and stance mask of one foot.

    Returns
    -------
    position : ndarray of shape (n_frames, 3)
    pitch : ndarray of shape (n_frames,)
    stance : ndarray of shape (n_frames,) of bool
    """
    cyc = t / period + offset
    c = np.floor(cyc)
    phase = cyc - c
    stance = phase < p.duty
    land = speed * (c + p.duty / 2 - offset) * period  # z of the foot in this cycle's stance
    s = np.clip((phase - p.duty) / (1 - p.duty), 0.0, 1.0)
    z = land + np.where(stance, 0.0, p.stride * _min_jerk(s))
    lift = np.where(stance, 0.0, _swing_lift(s))
    pos = np.stack([np.full_like(t, side * HIP_HALF_WIDTH * 0.9), ANKLE_HEIGHT + p.foot_lift * lift, z], axis=1)
    return pos, np.radians(12.0) * lift, stance


def _frame(axis_y: np.ndarray, hinge: np.ndarray) -> np.ndarray:
    """Global rotation whose local +Y is ``axis_y`` and local +X is near ``hinge``."""
    x = hinge - np.sum(hinge * axis_y, -1, keepdims=True) * axis_y
    x /= np.linalg.norm(x, axis=-1, keepdims=True)
    z = np.cross(x, axis_y)
    return quat.from_matrix(np.stack([x, axis_y, z], axis=-1))


def _leg_ik(hip: np.ndarray, ankle: np.ndarray, forward: np.ndarray, hinge: np.ndarray):
    """Global rotations of thigh and shank reaching ``ankle`` from ``hip``, knee towards ``forward``."""
    d_vec = ankle - hip
    d = np.linalg.norm(d_vec, axis=-1, keepdims=True)
    u = d_vec / d
    d = np.minimum(d, 0.9995 * (THIGH + SHANK))
    cos_a = (THIGH ** 2 + d ** 2 - SHANK ** 2) / (2 * THIGH * d)
    a = np.arccos(np.clip(cos_a, -1.0, 1.0))
    fp = forward - np.sum(forward * u, -1, keepdims=True) * u
    fp /= np.linalg.norm(fp, axis=-1, keepdims=True)
    knee = hip + THIGH * (np.cos(a) * u + np.sin(a) * fp)
    thigh_dir = (knee - hip) / THIGH
    shank_dir = hip + d * u - knee
    shank_dir /= np.linalg.norm(shank_dir, axis=-1, keepdims=True)
    return _frame(-thigh_dir, hinge), _frame(-shank_dir, hinge)


def _rx(deg):
    return quat.about_axis(np.radians(deg), X_AXIS)


def _ry(deg):
    return quat.about_axis(np.radians(deg), Y_AXIS)


def _rz(deg):
    return quat.about_axis(np.radians(deg), Z_AXIS)


def generate(style: str | GaitParams = "walk", *, cycles: int = 3, fps: float = 120.0, seed: int = 0) -> Motion:
    """A looping gait of whole cycles.

    Parameters
    ----------
    style : {"walk", "run", "sneak"} or GaitParams
    cycles : int
        Gait cycles in the clip (each has two steps).
    fps : float
    seed : int
        Seeds a small variation of the style's parameters; the same seed
        gives the same motion.

    Returns
    -------
    Motion
        ``cycles * round(fps * 120 / cadence)`` frames; playing it in a loop
        continues the gait seamlessly (the root advances by ``stride`` per
        cycle).
    """
    base = STYLES[style] if isinstance(style, str) else style
    p = _vary(base, np.random.default_rng(seed))
    sk = cmu_like_skeleton()
    per_cycle = int(round(fps * 120.0 / p.cadence))
    period = per_cycle / fps
    speed = p.stride / period
    n = per_cycle * cycles
    t = np.arange(n) / fps
    phase_l = (t / period) % 1.0

    yaw = -p.pelvis_turn * np.cos(2 * np.pi * phase_l)
    pelvis_pitch = 0.3 * p.trunk_lean
    pelvis_rot = quat.mul(_ry(yaw), _rx(np.full(n, pelvis_pitch)))
    sway = 0.25 * np.cos(2 * np.pi * (phase_l - p.duty / 2))
    forward = quat.rotate(pelvis_rot, Z_AXIS)
    hinge = quat.rotate(pelvis_rot, X_AXIS)

    feet = {}
    for name, offset, side in (("Left", 0.0, 1.0), ("Right", 0.5, -1.0)):
        feet[name] = _foot_track(t, period, speed, p, offset, side)

    # The highest pelvis height every stance leg can reach, with the style's bob shape.
    shape = np.cos(4 * np.pi * (phase_l - p.duty / 2))
    limits = []
    for name, side in (("Left", 1.0), ("Right", -1.0)):
        ankle, _, stance = feet[name]
        hip_off = quat.rotate(pelvis_rot, np.array([side * HIP_HALF_WIDTH, -HIP_DROP, 0.0]))
        horiz = np.stack([sway + hip_off[:, 0], speed * t + hip_off[:, 2]], 1) - ankle[:, [0, 2]]
        reach = np.sqrt(np.maximum((REACH * (THIGH + SHANK)) ** 2 - np.sum(horiz ** 2, 1), 0.0))
        limits.append(np.where(stance, ankle[:, 1] + reach - hip_off[:, 1] - p.bob * shape, np.inf))
    h_base = np.min(np.minimum(*limits)) - p.crouch
    pelvis = np.stack([sway, h_base + p.bob * shape, speed * t], 1)

    rot = quat.identity((n, sk.n_joints))
    J = sk.index
    rot[:, 0] = pelvis_rot
    for name, side in (("Left", 1.0), ("Right", -1.0)):
        ankle, pitch, _ = feet[name]
        hip = pelvis + quat.rotate(pelvis_rot, np.array([side * HIP_HALF_WIDTH, -HIP_DROP, 0.0]))
        g_thigh, g_shank = _leg_ik(hip, ankle, forward, hinge)
        g_foot = quat.about_axis(-pitch, X_AXIS)
        rot[:, J(f"{name}UpLeg")] = quat.mul(quat.conjugate(pelvis_rot), g_thigh)
        rot[:, J(f"{name}Leg")] = quat.mul(quat.conjugate(g_thigh), g_shank)
        rot[:, J(f"{name}Foot")] = quat.mul(quat.conjugate(g_shank), g_foot)

    rest_lean = p.trunk_lean - pelvis_pitch
    for joint, share, twist in (("LowerBack", 0.35, -0.5), ("Spine", 0.35, -0.6), ("Spine1", 0.3, -0.5)):
        rot[:, J(joint)] = quat.mul(_ry(twist * yaw), _rx(np.full(n, share * rest_lean)))
    rot[:, J("Neck1")] = _rx(np.full(n, -0.35 * p.trunk_lean))
    rot[:, J("Head")] = quat.mul(_ry(0.6 * yaw), _rx(np.full(n, -0.35 * p.trunk_lean)))

    for name, side in (("Left", 1.0), ("Right", -1.0)):
        ankle = feet[name][0]
        ahead = np.clip((ankle[:, 2] - pelvis[:, 2]) / (p.stride / 2), -1.0, 1.0)
        swing = p.arm_swing * ahead
        down = -side * (90.0 - p.arm_spread)
        rot[:, J(f"{name}Arm")] = quat.mul(_rx(swing), _rz(np.full(n, down)))
        elbow = p.elbow + 0.3 * p.arm_swing * np.maximum(-ahead, 0.0)
        rot[:, J(f"{name}ForeArm")] = _ry(-side * elbow)

    return Motion.from_rotations(sk, quat.normalize(rot), pelvis, fps)
