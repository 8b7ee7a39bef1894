"""The ``--joint-map`` option, one definition for every command that reads a skeleton."""

from __future__ import annotations


def add_joint_map_option(p) -> None:
    p.add_argument("--joint-map", metavar="MAP.json", default=None,
                   help="JSON object from joint role to joint name (left_hip, left_knee, left_ankle, pelvis, "
                        "head, ...), overriding the roles found by name and shape; rtedit info --json prints "
                        "the roles found as such a map")


def joint_map_from_args(args) -> dict:
    """The ``--joint-map`` file's contents, or an empty map."""
    path = getattr(args, "joint_map", None)
    if not path:
        return {}
    from rtedit.motion.roles import read_joint_map
    return read_joint_map(path)
