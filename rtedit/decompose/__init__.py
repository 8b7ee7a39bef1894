"""ICA decomposition of motion: the estimator, joined data and models on disk (numeric core)."""

from rtedit.decompose.features import FeatureData, features
from rtedit.decompose.ica import ConvergenceWarning, MotionICA
from rtedit.decompose.prepare import join

__all__ = ["MotionICA", "ConvergenceWarning", "FeatureData", "features", "join"]
