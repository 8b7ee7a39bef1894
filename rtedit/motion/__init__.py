"""Skeletons, motions, kinematics and feature representations (numeric core)."""

from rtedit.motion.skeleton import Skeleton
from rtedit.motion.motion import Motion, concatenate
from rtedit.motion.kinematics import forward_kinematics, positions, bone_lengths, height

__all__ = ["Skeleton", "Motion", "concatenate", "forward_kinematics", "positions",
           "bone_lengths", "height"]
