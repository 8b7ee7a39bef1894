"""Make rtedit's shipped face asset from the shared ICT-FaceKit file.

    python tools/make_face_asset.py [SOURCE.npz] [-o assets/face/ict_face.npz]

SOURCE defaults to ``../shared/data/face/ict_face.npz`` (the ICT-FaceKit
generic neutral face and its expression shapes, USC Institute for Creative
Technologies, MIT licence). What is kept:

- every vertex of the neutral mesh (11,248: face, then head and neck), as
  float32, bit for bit: vertex indices keep their meaning
  (``face_vertex_count`` = 9,409, the narrow face area the first 6,706,
  ``landmarks_multipie68``);
- the quads;
- 55 of the 57 expression shapes, the deltas quantised to int16 steps of
  ``STEP`` cm (error at most ``STEP / 2`` = 1 micrometre per coordinate); the
  two ``PupilDilate`` shapes are left out: they move only eyeball vertices,
  which this mesh does not have (their largest delta is 0.005 cm).

The ICT-FaceKit's MIT notice is copied beside the asset.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
SOURCE = REPO.parent / "shared" / "data" / "face" / "ict_face.npz"
OUT = REPO / "assets" / "face" / "ict_face.npz"
LICENCE = "ICT-FaceKit-LICENSE.txt"
FORMAT = "rtedit-face/1"
STEP = 2e-4  # cm per int16 step of the expression deltas
NARROW_FACE_VERTEX_COUNT = 6706
LEFT_OUT = ("PupilDilate_L", "PupilDilate_R")


def make(source: Path, out: Path) -> dict:
    """Write the reduced asset; return its figures (size, precision)."""
    src = np.load(source, allow_pickle=False)
    names = [str(n) for n in src["expression_names"]]
    keep = [i for i, n in enumerate(names) if n not in LEFT_OUT]
    deltas = src["expression_deltas"][keep].astype(np.float64)
    q = np.round(deltas / STEP)
    if np.abs(q).max() > 32767:
        raise SystemExit(f"a delta of {np.abs(deltas).max():.3f} cm does not fit int16 steps of {STEP} cm")
    q = q.astype(np.int16)
    error = float(np.abs(q * STEP - deltas).max())
    neutral = np.asarray(src["neutral"], dtype=np.float32)
    quads = np.asarray(src["quads"], dtype=np.int32)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, "wb") as f:
        np.savez_compressed(
            f, format=np.array(FORMAT), neutral=neutral, quads=quads,
            expression_names=np.array([names[i] for i in keep]), expression_deltas_int16=q,
            expression_delta_step=np.array(STEP), expression_delta_max_error=np.array(error),
            landmarks_multipie68=np.asarray(src["landmarks_multipie68"], dtype=np.int32),
            face_vertex_count=np.array(int(src["face_vertex_count"]), dtype=np.int32),
            narrow_face_vertex_count=np.array(NARROW_FACE_VERTEX_COUNT, dtype=np.int32),
            units=np.array(str(src["units"])),
            source=np.array("ICT-FaceKit generic neutral face (USC Institute for Creative Technologies, "
                            "github.com/ICT-VGL/ICT-FaceKit, MIT licence: ICT-FaceKit-LICENSE.txt); "
                            "made by tools/make_face_asset.py"))
    licence = source.parent / LICENCE
    if licence.is_file():
        shutil.copyfile(licence, out.parent / LICENCE)
    elif not (out.parent / LICENCE).is_file():
        raise SystemExit(f"{licence}: the MIT notice must ship beside the asset")
    return {"path": str(out), "bytes": out.stat().st_size, "shapes": len(keep), "vertices": len(neutral),
            "max_delta_error_cm": error}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("source", nargs="?", default=str(SOURCE))
    p.add_argument("-o", "--out", default=str(OUT))
    args = p.parse_args(argv)
    figures = make(Path(args.source), Path(args.out))
    print(", ".join(f"{k} {v}" for k, v in figures.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
