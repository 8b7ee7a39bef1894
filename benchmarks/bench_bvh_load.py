"""Loading a 31-joint BVH with forward kinematics: rtedit beside bvhio, same file, same run.

The file is CMU 35_01 with its motion lines repeated to 1,200 frames.
Target: 50,000 frames per second or more (under 24 ms for 1,200 frames).

Run: python benchmarks/bench_bvh_load.py
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from _common import best_and_median, clip

FRAMES = 1200


def make_file(folder: Path) -> Path:
    text = clip("cmu/35_01.bvh").read_text()
    head, body = text.split("Frame Time:", 1)
    head = head.rsplit("Frames:", 1)[0]
    lines = [ln for ln in body.splitlines()[1:] if ln.strip()]
    motion = (lines * (FRAMES // len(lines) + 1))[:FRAMES]
    path = folder / "35_01_x1200.bvh"
    path.write_text(f"{head}Frames: {FRAMES}\nFrame Time: .0083333\n" + "\n".join(motion) + "\n")
    return path


def main() -> None:
    from rtedit.io.bvh_reader import read_bvh
    from rtedit.motion.kinematics import positions
    with tempfile.TemporaryDirectory() as tmp:
        path = make_file(Path(tmp))
        rows = [("rtedit read_bvh + forward kinematics", lambda: positions(read_bvh(path)), 15)]
        try:
            import bvhio
            rows.append(("bvhio.readAsBvh (parse only)", lambda: bvhio.readAsBvh(str(path)), 3))
            rows.append(("bvhio.readAsHierarchy (parse + transforms)", lambda: bvhio.readAsHierarchy(str(path)), 3))
        except ImportError:
            print("bvhio not installed (pip install -e '.[bench]'): baseline skipped")
        print(f"{FRAMES} frames, 31 joints (+7 End Sites), 96 channels")
        print(f"{'reader':45} {'best ms':>9} {'median ms':>10} {'frames/s':>10}")
        for name, fn, repeat in rows:
            best, median = best_and_median(fn, repeat=repeat, warmup=1)
            print(f"{name:45} {best * 1e3:9.1f} {median * 1e3:10.1f} {FRAMES / median:10.0f}")


if __name__ == "__main__":
    main()
