"""A CMU-like 31-joint skeleton (plus 7 End Sites) with its own proportions.

Same joint names, tree and channel layout as the CMU BVH conversion, so that
the built-in motions can be joined with CMU and Xia clips. Units are CMU's
(about 0.0564 m each): a standing hip height of about 17.8. The rest pose
stands with straight legs and arms held out sideways, facing +Z, Y up.
"""

from __future__ import annotations

import numpy as np

from rtedit.motion.skeleton import Skeleton

ROOT_CHANNELS = ("Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation", "Xrotation")
JOINT_CHANNELS = ("Zrotation", "Yrotation", "Xrotation")

THIGH = 7.6
SHANK = 7.6
ANKLE_HEIGHT = 1.0
HIP_DROP = 1.6
HIP_HALF_WIDTH = 1.7
FOOT = (0.0, -ANKLE_HEIGHT, 2.4)
TOE = (0.0, 0.0, 1.1)


def _tree() -> list[tuple[str, str | None, tuple[float, float, float]]]:
    """(name, parent, offset) in CMU order; End Sites are named ``<parent>_End``."""
    t: list[tuple[str, str | None, tuple[float, float, float]]] = [("Hips", None, (0.0, 0.0, 0.0))]
    for side, s in (("Left", 1.0), ("Right", -1.0)):
        hip = "LHipJoint" if s > 0 else "RHipJoint"
        t += [(hip, "Hips", (0.0, 0.0, 0.0)),
              (f"{side}UpLeg", hip, (s * HIP_HALF_WIDTH, -HIP_DROP, 0.0)),
              (f"{side}Leg", f"{side}UpLeg", (0.0, -THIGH, 0.0)),
              (f"{side}Foot", f"{side}Leg", (0.0, -SHANK, 0.0)),
              (f"{side}ToeBase", f"{side}Foot", FOOT),
              (f"{side}ToeBase_End", f"{side}ToeBase", TOE)]
    t += [("LowerBack", "Hips", (0.0, 0.0, 0.0)),
          ("Spine", "LowerBack", (0.0, 2.0, -0.15)),
          ("Spine1", "Spine", (0.0, 2.0, 0.0)),
          ("Neck", "Spine1", (0.0, 0.0, 0.0)),
          ("Neck1", "Neck", (0.0, 1.7, 0.15)),
          ("Head", "Neck1", (0.0, 1.7, 0.0)),
          ("Head_End", "Head", (0.0, 1.8, 0.0))]
    for side, s in (("Left", 1.0), ("Right", -1.0)):
        thumb = "LThumb" if s > 0 else "RThumb"
        t += [(f"{side}Shoulder", "Spine1", (0.0, 0.0, 0.0)),
              (f"{side}Arm", f"{side}Shoulder", (s * 3.3, 1.0, -0.3)),
              (f"{side}ForeArm", f"{side}Arm", (s * 5.0, 0.0, 0.0)),
              (f"{side}Hand", f"{side}ForeArm", (s * 3.5, 0.0, 0.0)),
              (f"{side}FingerBase", f"{side}Hand", (0.0, 0.0, 0.0)),
              (f"{side}HandIndex1", f"{side}FingerBase", (s * 0.5, 0.0, 0.0)),
              (f"{side}HandIndex1_End", f"{side}HandIndex1", (s * 0.4, 0.0, 0.0)),
              (thumb, f"{side}Hand", (0.0, 0.0, 0.0)),
              (f"{thumb}_End", thumb, (s * 0.37, 0.0, 0.37))]
    return t


def cmu_like_skeleton() -> Skeleton:
    """The built-in skeleton: 31 joints with channels and 7 End Sites."""
    tree = _tree()
    names = [n for n, _, _ in tree]
    parents = [-1 if p is None else names.index(p) for _, p, _ in tree]
    ends = [n.endswith("_End") for n in names]
    channels = [() if e else (ROOT_CHANNELS if p is None else JOINT_CHANNELS)
                for (n, p, _), e in zip(tree, ends)]
    return Skeleton(tuple(names), np.array(parents), np.array([o for _, _, o in tree]),
                    tuple(channels), tuple(ends))
