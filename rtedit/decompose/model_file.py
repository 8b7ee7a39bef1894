"""Fitted models on disk: NPZ with ``format = rtedit-model/1``, loaded without pickle."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np

from rtedit.decompose.features import FeatureData
from rtedit.decompose.particles import ParticleData
from rtedit.decompose.ica import INDEPENDENCE, MotionICA
from rtedit.decompose.prepare import PreparedClip
from rtedit.errors import FileFormatError, MotionError
from rtedit.io.bvh_reader import MAX_POSITION
from rtedit.io.npz_motion import pack, read_npz, unpack
from rtedit.motion import representations
from rtedit.motion.motion import Motion
from rtedit.motion.point_motion import PointMotion
from rtedit.motion.representations import REPRESENTATIONS
from rtedit.io.safe_write import write_npz

MODEL_FORMAT = "rtedit-model/1"


def model_arrays(model: MotionICA) -> dict:
    """Everything that restores ``model`` (fitted arrays, data, preparation)."""
    fd = model.data_
    meta = {"params": model.get_params(), "n_iter": model.n_iter_, "converged": model.converged_,
            "retries": model.retries_, "representation": fd.representation,
            "frame_ranges": [list(r) for r in fd.frame_ranges], "names": list(fd.names),
            "clips": [{"start": c.start, "stop": c.stop, "per_frame_facing": c.per_frame_facing} for c in fd.clips]}
    if isinstance(fd, ParticleData):
        meta["particles"] = {"attributes": list(fd.attribute_names), "scales": list(fd.attribute_scales)}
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
    write_npz(path, {**model_arrays(model), **(extra or {})}, force=force, inputs=inputs)


def load_model(path) -> MotionICA:
    """Read a model written by :func:`save_model`.

    Raises
    ------
    FileFormatError
        Naming the key (or the byte of the zip archive) at fault: a missing
        or malformed array, one whose shape disagrees with the others, a
        value that is not finite, a malformed ``meta`` entry.
    """
    path = str(path)
    z = read_npz(path, FileFormatError)
    fmt = z.text("format") if "format" in z else None
    if fmt != MODEL_FORMAT:
        z.fail("format", f"is {'missing' if fmt is None else repr(fmt[:40])}: not an rtedit model "
                         f"(expected {MODEL_FORMAT!r})")
    meta = _meta(z)
    x = z.floats("x", (None, None), "(frames, dims)", limit=MAX_VALUE)
    n, dims = x.shape
    if n < 2 or dims < 1:
        z.fail("x", f"must have at least two frames and one column, not shape {x.shape}")
    mean = z.floats("mean", (dims,), f"({dims},) like the columns of key 'x'", limit=MAX_VALUE)
    mixing = z.floats("mixing", (dims, None), f"({dims}, components) like the columns of key 'x'", limit=MAX_VALUE)
    k = mixing.shape[1]
    if not 1 <= k <= min(n, dims):
        z.fail("mixing", f"has {k} components; a model of key 'x' {x.shape} has 1 to {min(n, dims)}")
    sources = z.floats("sources", (n, k), f"({n}, {k}): the rows of key 'x', the columns of key 'mixing'",
                       limit=MAX_VALUE)
    explained = z.floats("explained_variance", (k,), f"({k},) like the columns of key 'mixing'", limit=MAX_VALUE)
    representation = meta["representation"]
    reference = unpack("reference_", z) if "reference_kind" in z else None
    particles = meta.get("particles")
    _check_reference(z, reference, representation, n, dims, len(particles["attributes"]) if particles else 0)
    ranges = tuple(tuple(r) for r in meta["frame_ranges"])
    for i, (a, b) in enumerate(ranges):
        if b > n:
            z.fail("meta", f"frame_ranges[{i}] = [{a}, {b}] goes past the {n} rows of key 'x'")
    if len(meta["names"]) != len(ranges):
        z.fail("meta", f"has {len(meta['names'])} names for {len(ranges)} frame_ranges")
    if meta["clips"] and len(meta["clips"]) != len(ranges):
        z.fail("meta", f"has {len(meta['clips'])} clips for {len(ranges)} frame_ranges")
    clips = tuple(_clip(z, i, c, ranges[i]) for i, c in enumerate(meta["clips"]))
    try:
        if particles is not None:
            fd = _particle_data(z, x, reference, ranges, tuple(meta["names"]), particles)
        else:
            fd = FeatureData(x, representation, reference, ranges, tuple(meta["names"]), clips)
    except MotionError as e:
        z.fail("x", str(e))
    model = MotionICA(**meta["params"])
    model.mean_, model.mixing_, model.sources_, model.explained_variance_ = mean, mixing, sources, explained
    model.n_iter_, model.converged_, model.retries_ = meta["n_iter"], meta["converged"], list(meta["retries"])
    model.data_ = fd
    model._unmixing = None
    return model


MAX_VALUE = MAX_POSITION   # features, mixing and sources; beyond this reconstructions overflow


def _meta(z) -> dict:
    """The ``meta`` entry, every field checked (errors say ``key 'meta' field ...``)."""
    meta = z.json("meta")

    def fail(field, message):
        z.fail("meta", f"{field} {message}")

    def need(d, field, where, check, what):
        if field not in d:
            fail(f"{where}{field}", "is missing")
        if not check(d[field]):
            fail(f"{where}{field}", f"must be {what}, not {str(d[field])[:60]}")
        return d[field]

    if not isinstance(meta, dict):
        z.fail("meta", "must be a JSON object")
    params = need(meta, "params", "", lambda v: isinstance(v, dict), "an object")
    unknown = sorted(set(params) - set(MotionICA().get_params()))
    if unknown:
        fail(f"params.{unknown[0]}", "is not a MotionICA parameter")
    checks = {"n_components": (lambda v: v is None or (_int(v) and 1 <= v < 2 ** 31), "null or a whole number >= 1"),
              "variance": (lambda v: _num(v) and 0 < v <= 1, "a number in (0, 1]"),
              "representation": (lambda v: isinstance(v, str) and v in REPRESENTATIONS,
                                 f"one of {', '.join(REPRESENTATIONS)}"),
              "random_state": (lambda v: _int(v) and 0 <= v < 2 ** 32, "a whole number 0 .. 2**32 - 1"),
              "max_iter": (lambda v: _int(v) and 1 <= v < 2 ** 31, "a whole number >= 1"),
              "tol": (lambda v: _num(v) and v > 0, "a positive number"),
              "independence": (lambda v: v in INDEPENDENCE, " or ".join(INDEPENDENCE))}
    for field in params:
        check, what = checks[field]
        need(params, field, "params.", check, what)
    need(meta, "n_iter", "", lambda v: _int(v) and v >= 0, "a whole number >= 0")
    need(meta, "converged", "", lambda v: isinstance(v, bool), "true or false")
    need(meta, "retries", "", lambda v: isinstance(v, list) and all(isinstance(r, str) for r in v), "a list of text")
    need(meta, "representation", "", lambda v: isinstance(v, str) and (v in REPRESENTATIONS or v in ("markers", "raw")),
         f"one of {', '.join(REPRESENTATIONS)}, markers, raw")
    need(meta, "frame_ranges", "", lambda v: isinstance(v, list) and v and all(
        isinstance(r, list) and len(r) == 2 and _int(r[0]) and _int(r[1]) and 0 <= r[0] < r[1] for r in v),
        "a list of [start, stop] with 0 <= start < stop")
    need(meta, "names", "", lambda v: isinstance(v, list) and all(isinstance(s, str) for s in v), "a list of text")
    clips = need(meta, "clips", "", lambda v: isinstance(v, list) and all(isinstance(c, dict) for c in v),
                 "a list of objects")
    for i, c in enumerate(clips):
        need(c, "start", f"clips[{i}].", lambda v: _int(v) and v >= 0, "a whole number >= 0")
        need(c, "stop", f"clips[{i}].", lambda v: _int(v) and v > c["start"], "a whole number above start")
        need(c, "per_frame_facing", f"clips[{i}].", lambda v: isinstance(v, bool), "true or false")
    return meta


def _particle_data(z, x, reference, ranges, names, particles: dict) -> ParticleData:
    """Particle feature data again: each joined motion is its rows of the reference."""
    if not isinstance(reference, PointMotion) or reference.kind != "particles":
        z.fail("reference_kind", "must be particles for a model of particles (key 'meta' field particles)")
    attributes, scales = particles.get("attributes"), particles.get("scales")
    if not (isinstance(attributes, list) and all(isinstance(a, str) for a in attributes)
            and isinstance(scales, list) and len(scales) == len(attributes) and all(_num(v) and v > 0 for v in scales)):
        z.fail("meta", "particles must hold 'attributes' (names) and as many positive 'scales'")
    for a in attributes:
        if a not in reference.attributes:
            z.fail("reference_attribute_names", f"has no attribute {a!r}, which key 'meta' says was decomposed")
    motions = []
    for a, b in ranges:
        alive = None if reference.alive is None else reference.alive[a:b]
        motions.append(replace(reference, positions=reference.positions[a:b], alive=alive,
                               attributes={k: v[a:b] for k, v in reference.attributes.items()}))
    return ParticleData(x, "markers", reference, ranges, names, (), motions=tuple(motions),
                        attribute_names=tuple(attributes), attribute_scales=tuple(float(v) for v in scales))


def _int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and -2 ** 63 <= v < 2 ** 63


def _num(v) -> bool:
    return _int(v) or (isinstance(v, float) and math.isfinite(v))


def _check_reference(z, reference, representation: str, n: int, dims: int, attributes: int = 0) -> None:
    """The reference motion must be what the columns of ``x`` decode against."""
    if representation == "raw":
        return
    if reference is None:
        z.fail("reference_kind", f"is missing: a {representation!r} model decodes against its reference motion")
    key = "reference_rotations" if isinstance(reference, Motion) else "reference_positions"
    if (representation == "markers") != isinstance(reference, PointMotion):
        z.fail("reference_kind", f"is {'points' if isinstance(reference, PointMotion) else 'skeleton'}, which a "
                                 f"{representation!r} model cannot decode against")
    if reference.n_frames != n:
        z.fail(key, f"has {reference.n_frames} frames but key 'x' has {n} rows")
    if isinstance(reference, PointMotion):
        want = reference.n_points * (3 + attributes)
    else:
        want = representations.get(representation).encode(reference.frames(0, 1)).shape[1]
    if want != dims:
        z.fail(key, f"gives {want} {representation} columns but key 'x' has {dims}"
                    + (" (the skeleton of key 'reference_skeleton' decides how many)" if isinstance(reference, Motion)
                       else ""))


def _clip(z, i: int, c: dict, frame_range: tuple) -> PreparedClip:
    original, motion = unpack(f"clip{i}_original_", z), unpack(f"clip{i}_motion_", z)
    for what, m in (("original", original), ("motion", motion)):
        if not isinstance(m, Motion):
            z.fail(f"clip{i}_{what}_kind", "must be 'skeleton': joined clips are skeletal")
    rows = frame_range[1] - frame_range[0]
    if motion.n_frames != rows:
        z.fail(f"clip{i}_motion_rotations", f"has {motion.n_frames} frames but key 'meta' frame_ranges[{i}] "
                                            f"holds {rows}")
    if c["stop"] > original.n_frames:
        z.fail("meta", f"clips[{i}].stop = {c['stop']} is past the {original.n_frames} frames of "
                       f"key 'clip{i}_original_rotations'")
    turned = z.floats(f"clip{i}_turned_by", (motion.n_frames,), f"({motion.n_frames},) like the clip's frames",
                      limit=MAX_VALUE)
    return PreparedClip(original, motion, c["start"], c["stop"], turned, c["per_frame_facing"])
