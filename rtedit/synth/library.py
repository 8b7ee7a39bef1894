"""A synthetic motion library: many built-in gaits, each with its own cadence, stride, posture and arm swing.

Clip ``i`` of a library is drawn from ``numpy.random.default_rng([seed, i])``
alone, so a library's first N clips are the same whatever N is, and the same
seed always gives the same files.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from rtedit.motion.motion import Motion
from rtedit.synth.gait import STYLES, GaitParams, generate

KINDS = ("walk", "run", "sneak")
KIND_SHARES = (0.6, 0.25, 0.15)


@dataclass(frozen=True)
class LibraryClip:
    """One clip of a synthetic library.

    Attributes
    ----------
    name : str
        Its file's path inside the library, ``<kind>/<kind>_<number>.bvh``.
    kind : str
        The built-in gait it varies (walk, run or sneak).
    params : GaitParams
    seed : int
        The seed of its small per-clip variation (:func:`rtedit.synth.gait.generate`).
    """

    name: str
    kind: str
    params: GaitParams
    seed: int

    def motion(self, cycles: int = 2) -> Motion:
        """The clip's motion, ``cycles`` gait cycles long."""
        return generate(self.params, cycles=cycles, seed=self.seed)


def library_clip(i: int, seed: int = 0) -> LibraryClip:
    """Clip ``i`` of the library of ``seed``: a gait with cadence and stride within +-15 %, trunk lean
    within +-8 degrees, crouch up to +0.6 units and arm swing within +-40 % of its kind's."""
    rng = np.random.default_rng([seed, i])
    kind = KINDS[int(rng.choice(len(KINDS), p=KIND_SHARES))]
    p = STYLES[kind]
    g = rng.uniform(-1.0, 1.0, size=5)
    params = replace(p, cadence=p.cadence * (1 + 0.15 * g[0]), stride=p.stride * (1 + 0.15 * g[1]),
                     trunk_lean=p.trunk_lean + 8.0 * g[2], crouch=p.crouch + 0.3 * (1 + g[3]),
                     arm_swing=p.arm_swing * (1 + 0.4 * g[4]))
    return LibraryClip(f"{kind}/{kind}_{i + 1:04d}.bvh", kind, params, int(rng.integers(2 ** 31)))


def library(n: int, seed: int = 0) -> list[LibraryClip]:
    """The first ``n`` clips of the library of ``seed``."""
    return [library_clip(i, seed) for i in range(n)]


def write_library(folder: str | Path, n: int, *, seed: int = 0, cycles: int = 2, force: bool = False) -> list[Path]:
    """Write the first ``n`` clips as BVH files under ``folder`` (atomically, none over an existing file
    without ``force``); returns their paths."""
    from rtedit.io.bvh_writer import write_bvh
    from rtedit.io.safe_write import check_output
    folder = Path(folder)
    clips = library(n, seed)
    for clip in clips:
        (folder / clip.name).parent.mkdir(parents=True, exist_ok=True)
        check_output(folder / clip.name, force=force)
    for clip in clips:
        write_bvh(clip.motion(cycles), folder / clip.name, force=force)
    return [folder / clip.name for clip in clips]
