"""Projecting a motion that was not in the training set into a model (5.1.5)."""

from __future__ import annotations

import copy

from rtedit.decompose.features import FeatureData, features
from rtedit.decompose.ica import MotionICA
from rtedit.decompose.particles import ParticleData, projectable
from rtedit.decompose.prepare import prepare_clip
from rtedit.errors import RteditError
from rtedit.motion import representations
from rtedit.motion.motion import Motion


def project_into(model: MotionICA, data) -> MotionICA:
    """A copy of ``model`` whose data are ``data`` and whose sources are ``(P A)^+ (y - E{x})``.

    A skeletal motion is prepared as the model's base clip was (reference
    pose left out, resampled and retargeted onto the base skeleton, turned
    to the common facing), so edits replay on it and export in its own frame.
    """
    fd = model.data_
    if isinstance(data, Motion):
        if fd.representation not in representations.REPRESENTATIONS:
            raise RteditError(f"this model was fitted on {fd.representation} data, not on a skeleton")
        base = fd.clips[0].motion if fd.clips else fd.reference
        clip = prepare_clip(data, base, facing="auto")
        x = representations.get(fd.representation).encode(clip.motion)
        new = FeatureData(x, fd.representation, clip.motion, ((0, x.shape[0]),), ("projected",), (clip,))
    elif isinstance(fd, ParticleData):
        new = projectable(fd, data)
    else:
        new = features(data)
        if new.representation != fd.representation:
            raise RteditError(f"cannot project {new.representation} data into a {fd.representation} model")
    if new.x.shape[1] != model.mean_.shape[0]:
        raise RteditError(f"the motion has {new.x.shape[1]} dims, the model {model.mean_.shape[0]}")
    projected = copy.copy(model)
    projected.sources_ = model.transform(new.x)
    projected.data_ = new
    return projected
