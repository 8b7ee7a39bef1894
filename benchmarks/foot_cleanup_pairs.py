"""Foot clean-up on the real pairs of issue 13: the output's foot slide, lowest foot and knee speed
against the base's, with the default settings and with clean-up off (the baseline), in one run;
and the share of the way to the style's trunk lean and knee flexion the result went.

Usage: python benchmarks/foot_cleanup_pairs.py [--data DIR]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
from pathlib import Path

import numpy as np

from rtedit import pipeline
from rtedit.edit.settings import Preparation, Settings
from rtedit.edit.transfer import TransferSpec
from rtedit.motion.contacts import foot_quality
from rtedit.motion.kinematics import positions

PAIRS = [
    ("xia/neutral_01_000.bvh", "xia/depressed_13_000.bvh", None, 1),
    ("xia/neutral_01_000.bvh", "xia/strutting_01_000.bvh", None, 1),
    ("cmu/35_01.bvh", "cmu/35_17.bvh", None, 1),
    ("cmu/35_01.bvh", "cmu/139_33_first600.bvh", (120, 330), 1),
    ("cmu/35_01.bvh", "xia/depressed_13_000.bvh", None, 1),
    ("bandai/dataset-1_run_normal_001.bvh", "bandai/dataset-1_walk_old_001.bvh", None, 4),
    ("bandai/dataset-1_walk_normal_001.bvh", "bandai/dataset-1_walk_tired_001.bvh", None, 1),
]


def settings_for(style_range, loops: int, foot_ik: bool) -> Settings:
    s = Settings(prepare=Preparation(frames=(None, style_range), loops=(loops, 1)), transfer=TransferSpec())
    return dataclasses.replace(s, post=dataclasses.replace(s.post, foot_ik=foot_ik))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=os.environ.get("RTEDIT_SHARED_DATA", "../shared/data"))
    args = ap.parse_args()
    mocap = Path(args.data) / "mocap"
    print(f"{'pair':58s} {'clean-up':8s} {'slide':>7s} {'limit':>7s} {'floor':>7s} {'knee/s':>7s} "
          f"{'limit':>7s} {'s':>5s} {'':4s} {'lean':>5s} {'knee':>5s}")
    for base, style, frames, loops in PAIRS:
        for foot_ik in (False, True):
            t = time.perf_counter()
            try:
                out = pipeline.run([str(mocap / base), str(mocap / style)], settings_for(frames, loops, foot_ik))
            except Exception as e:  # a benchmark row, not a crash of the table
                print(f"{base} + {style}: {e}")
                break
            base_motion = out.transfer.model.data_.clips[0].motion
            r = foot_quality(base_motion.skeleton, positions(base_motion), out.transfer.finished.points,
                             base_motion.fps)
            print(f"{Path(base).stem + ' + ' + Path(style).stem:58s} {'on' if foot_ik else 'off':8s} "
                  f"{r['slide']:7.2f} {r['slide_limit']:7.2f} {r['lowest']:7.2f} {r['knee_speed']:7.0f} "
                  f"{r['knee_speed_limit']:7.0f} {time.perf_counter() - t:5.1f} {'ok' if r['ok'] else 'FAIL':4s} "
                  f"{out.figures()['moved_share']['trunk_lean']:5.2f} {out.figures()['moved_share']['knee_flexion']:5.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
