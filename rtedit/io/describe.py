"""What a file holds, for ``rtedit info``."""

from __future__ import annotations

import numpy as np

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
            "channels": sk.n_channels, "units": "file units (BVH states none)",
            "height": height(sk),
            "rotation_orders": sorted({sk.rotation_order(j) for j in sk.body_joints if sk.rotation_order(j)}),
            "position_joints": [sk.names[j] for j in range(sk.n_joints) if sk.position_axes(j)],
        }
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
    else:
        raise TypeError(f"cannot describe {type(data).__name__}")
    if info["frames"] < 2:
        problems.append("fewer than two frames")
    info["problems"] = problems
    return info


def format_description(info: dict) -> str:
    """Human-readable lines for :func:`describe`'s dictionary."""
    lines = [f"{info['path']}: {info['kind']}"]
    lines.append(f"  frames    {info['frames']} at {info['fps']:g} fps ({info['duration']:.3f} s)")
    if info["kind"] == "skeleton":
        lines.append(f"  joints    {info['joints']} (+{info['end_sites']} End Sites), {info['channels']} channels")
        lines.append(f"  rotation  {', '.join(info['rotation_orders']) or 'none'}; "
                     f"position channels on {', '.join(info['position_joints']) or 'no joint'}")
        lines.append(f"  height    {info['height']:.3f} {info['units']}")
    else:
        lines.append(f"  points    {info['points']}")
        lines.append(f"  units     {info['units']}")
        if info["regions"]:
            lines.append("  regions   " + ", ".join(f"{k} ({n})" for k, n in info["regions"].items()))
    for p in info["problems"]:
        lines.append(f"  warning: {p}")
    return "\n".join(lines)
