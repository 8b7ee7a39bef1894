"""Built-in procedural motions, so rtedit works with no data at all."""

from rtedit.synth.face import EMOTIONS, FaceTake, face_take, face_takes
from rtedit.synth.gait import STYLES, GaitParams, generate
from rtedit.synth.skeleton import cmu_like_skeleton

__all__ = ["STYLES", "GaitParams", "generate", "cmu_like_skeleton", "EMOTIONS", "FaceTake", "face_take", "face_takes"]
