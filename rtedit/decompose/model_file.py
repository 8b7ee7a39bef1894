"""Fitted models on disk: NPZ with ``format = rtedit-model/1``, loaded without pickle."""

from __future__ import annotations

import json
import zipfile

import numpy as np

from rtedit.decompose.features import FeatureData
from rtedit.decompose.ica import MotionICA
from rtedit.decompose.prepare import PreparedClip
from rtedit.errors import FileFormatError
from rtedit.io.npz_motion import pack, unpack
from rtedit.io.safe_write import write_atomic

MODEL_FORMAT = "rtedit-model/1"


def model_arrays(model: MotionICA) -> dict:
    """Everything that restores ``model`` (fitted arrays, data, preparation)."""
    fd = model.data_
    meta = {"params": model.get_params(), "n_iter": model.n_iter_, "converged": model.converged_,
            "retries": model.retries_, "representation": fd.representation,
            "frame_ranges": [list(r) for r in fd.frame_ranges], "names": list(fd.names),
            "clips": [{"start": c.start, "stop": c.stop, "per_frame_facing": c.per_frame_facing} for c in fd.clips]}
    arrays = {"format": np.array(MODEL_FORMAT), "meta": np.array(json.dumps(meta)), "mean": model.mean_,
              "mixing": model.mixing_, "sources": model.sources_, "explained_variance": model.explained_variance_,
              "x": fd.x}
    if fd.reference is not None:
        arrays.update(pack("reference_", fd.reference))
    for i, c in enumerate(fd.clips):
        arrays.update(pack(f"clip{i}_original_", c.original))
        arrays.update(pack(f"clip{i}_motion_", c.motion))
        arrays[f"clip{i}_turned_by"] = c.turned_by
    return arrays


def save_model(model: MotionICA, path, *, force: bool = False, inputs: tuple = (), extra: dict | None = None) -> None:
    """Write a fitted model; ``extra`` adds arrays (e.g. positions and component motions)."""
    arrays = model_arrays(model)
    arrays.update(extra or {})

    def write(tmp: str):
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)
    write_atomic(path, write, force=force, inputs=inputs, suffix=".npz")


def load_model(path) -> MotionICA:
    """Read a model written by :func:`save_model`."""
    path = str(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            if "format" not in z.files or str(z["format"]) != MODEL_FORMAT:
                found = str(z["format"]) if "format" in z.files else "no 'format' key"
                raise FileFormatError(f"not an rtedit model ({found}; expected {MODEL_FORMAT!r})", path)
            meta = json.loads(str(z["meta"]))
            reference = unpack("reference_", z, path) if "reference_kind" in z.files else None
            clips = tuple(PreparedClip(unpack(f"clip{i}_original_", z, path), unpack(f"clip{i}_motion_", z, path),
                                       c["start"], c["stop"], z[f"clip{i}_turned_by"], c["per_frame_facing"])
                          for i, c in enumerate(meta["clips"]))
            fd = FeatureData(z["x"], meta["representation"], reference, tuple(tuple(r) for r in meta["frame_ranges"]),
                             tuple(meta["names"]), clips)
            model = MotionICA(**meta["params"])
            model.mean_, model.mixing_, model.sources_ = z["mean"], z["mixing"], z["sources"]
            model.explained_variance_ = z["explained_variance"]
    except (OSError, zipfile.BadZipFile, EOFError) as e:
        raise FileFormatError(f"not a readable model file ({e})", path) from None
    except (KeyError, ValueError, TypeError) as e:
        if isinstance(e, FileFormatError):
            raise
        raise FileFormatError(f"model file is incomplete or malformed ({e})", path) from None
    model.n_iter_, model.converged_, model.retries_ = meta["n_iter"], meta["converged"], meta["retries"]
    model.data_ = fd
    model._unmixing = None
    return model
