"""What a file holds, for ``rtedit info``."""

from __future__ import annotations

import numpy as np

from rtedit.io import units_given
from rtedit.motion.motion import Motion
from rtedit.motion.point_motion import PointMotion


def describe(path: str, data) -> dict:
    """A JSON-ready summary of loaded data, with a list of ``problems``."""
    problems: list[str] = []
    if isinstance(data, Motion):
        from rtedit.motion.checks import leading_rest_pose
        from rtedit.motion.kinematics import height
        sk = data.skeleton
        joints = [sk.names[j] for j in sk.body_joints]
        info = {
            "path": path, "kind": "skeleton", "frames": data.n_frames, "fps": data.fps,
            "duration": data.duration, "joints": len(joints), "end_sites": int(sum(sk.end_sites)),
            "channels": sk.n_channels, "units": data.units,
            "units_guessed": path.lower().endswith(".bvh") and units_given() is None,
            "height": height(data),
            "rotation_orders": sorted({sk.rotation_order(j) for j in sk.body_joints if sk.rotation_order(j)}),
            "position_joints": [sk.names[j] for j in range(sk.n_joints) if sk.position_axes(j)],
        }
        from rtedit.motion.kinematics import positions
        from rtedit.motion.roles import roles_of
        first = positions(data.frames(0, min(data.n_frames, 2)))[-1] if data.n_frames else None
        roles = roles_of(sk, first)
        info["roles"] = roles.by_name()
        info["roles_guessed"] = sorted(roles.guessed, key=list(roles.joints).index)
        info["roles_mapped"] = sorted(roles.mapped, key=list(roles.joints).index)
        missing = [r for r in ("pelvis", "head", "left_hip", "left_knee", "left_ankle", "right_hip", "right_knee",
                               "right_ankle") if r not in roles.joints]
        if missing:
            problems.append(f"no joint found for role(s) {', '.join(missing)}: facing, posture figures and "
                            f"transfer need them; give them with --joint-map MAP.json")
        if leading_rest_pose(data):
            problems.append("frame 0 is a reference pose far from the captured frames "
                            "(as CMU clips have); decompose and transfer leave it out")
    elif isinstance(data, PointMotion):
        gaps = int(np.isnan(data.positions).any(axis=-1).sum())
        info = {"path": path, "kind": data.kind, "frames": data.n_frames, "fps": data.fps,
                "duration": data.duration, "points": data.n_points, "units": data.units,
                "regions": {k: len(v) for k, v in data.regions.items()}}
        if gaps:
            problems.append(f"{gaps} marker samples are missing (gaps)")
        if data.kind == "particles":
            info.update(_particle_info(data))
    else:
        raise TypeError(f"cannot describe {type(data).__name__}")
    if info["frames"] < 2:
        problems.append("fewer than two frames")
    info["problems"] = problems
    return info


def _in_metres(info: dict) -> str:
    from rtedit.motion.units import meters_per_unit
    mpu = meters_per_unit(info["units"])
    return "" if mpu is None else f" ({info['height'] * mpu:.2f} m)"


def _particle_info(data: PointMotion) -> dict:
    """Particles: how many exist when, and each attribute's range."""
    birth, death = data.lifetimes()
    alive = data.alive_mask
    count = alive.sum(axis=1)
    out = {"particles": data.n_points, "alive_per_frame": {"min": int(count.min()), "max": int(count.max())},
           "born_after_first_frame": int((birth > 0).sum()), "dead_before_last_frame": int(
               ((death >= 0) & (death < data.n_frames - 1)).sum()),
           "ids": {"min": int(data.ids.min()), "max": int(data.ids.max())} if data.n_points else None,
           "attributes": {}}
    for name, values in data.attributes.items():
        v = values[alive]
        out["attributes"][name] = {"min": float(v.min()), "max": float(v.max())} if v.size else None
    return out


def _role_lines(info: dict) -> list[str]:
    """The roles, one body part a line; ``?`` marks a role guessed from the skeleton's shape."""
    roles, guessed, mapped = info["roles"], set(info["roles_guessed"]), set(info["roles_mapped"])

    def shown(role: str) -> str:
        mark = "?" if role in guessed else ("*" if role in mapped else "")
        return f"{role.split('_', 1)[-1] if role.startswith(('left_', 'right_')) else role}={roles[role]}{mark}"

    groups = [("centre", [r for r in roles if not r.startswith(("left_", "right_"))]),
              ("left", [r for r in roles if r.startswith("left_")]),
              ("right", [r for r in roles if r.startswith("right_")])]
    lines = [f"  roles     {name:6} " + (", ".join(shown(r) for r in rs) or "none found") for name, rs in groups]
    notes = []
    if guessed:
        notes.append(f"? guessed from the skeleton's shape ({len(guessed)}): {', '.join(info['roles_guessed'])}")
    if mapped:
        notes.append("* from the joint map")
    if notes:
        lines.append("            " + "; ".join(notes))
    return lines


def format_description(info: dict) -> str:
    """Human-readable lines for :func:`describe`'s dictionary."""
    lines = [f"{info['path']}: {info['kind']}"]
    lines.append(f"  frames    {info['frames']} at {info['fps']:g} fps ({info['duration']:.3f} s)")
    if info["kind"] == "skeleton":
        lines.append(f"  joints    {info['joints']} (+{info['end_sites']} End Sites), {info['channels']} channels")
        lines.append(f"  rotation  {', '.join(info['rotation_orders']) or 'none'}; "
                     f"position channels on {', '.join(info['position_joints']) or 'no joint'}")
        lines.append(f"  height    {info['height']:.3f} units" + _in_metres(info))
        lines.append(f"  units     {info['units']}" + (" (guessed from the body's height: BVH states none; "
                                                       "--units sets it)" if info["units_guessed"] else ""))
        lines.extend(_role_lines(info))
    elif info["kind"] == "particles" and "particles" in info:
        alive = info["alive_per_frame"]
        lines.append(f"  particles {info['particles']}"
                     + (f" (ids {info['ids']['min']}..{info['ids']['max']})" if info["ids"] else ""))
        lives = f"{alive['min']} to {alive['max']} exist in a frame" if alive["min"] != alive["max"] \
            else "every one in every frame"
        lines.append(f"  alive     {lives}; {info['born_after_first_frame']} born after the first frame, "
                     f"{info['dead_before_last_frame']} gone before the last")
        lines.append(f"  units     {info['units']}")
        for name, r in info["attributes"].items():
            lines.append(f"  attribute {name}: " + (f"{r['min']:.6g} to {r['max']:.6g}" if r else "no values"))
        if not info["attributes"]:
            lines.append("  attribute none")
    else:
        lines.append(f"  points    {info['points']}")
        lines.append(f"  units     {info['units']}")
        if info["regions"]:
            lines.append("  regions   " + ", ".join(f"{k} ({n})" for k, n in info["regions"].items()))
    for p in info["problems"]:
        lines.append(f"  warning: {p}")
    return "\n".join(lines)
