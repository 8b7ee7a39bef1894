"""Marker takes (faces) on the method's commands: options, loading, and transfer's face branch.

``decompose``, ``analyze``, ``edit`` and ``transfer`` take marker files
(C3D, TRC, NPZ, and every other reader :func:`rtedit.io.load` knows) as they
take skeletons; this module holds what differs: ``--stable-markers`` (the
markers that fix the head's frame), the transfer of an emotion between
takes (``--mix PERCENT``, ``--translate``), its report, and output types.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from rtedit.cli import numbers
from rtedit.cli.output import print_json
from rtedit.cli.usage import UsageError
from rtedit.errors import RteditError
from rtedit.io import USD
from rtedit.render import usd_export

MARKER_SUFFIXES = (".c3d", ".trc", ".npz", *USD)


def add_stable_option(p) -> None:
    p.add_argument("--stable-markers", default=None, metavar="auto|NAME[,NAME...]",
                   help="face markers: the markers that move only with the head, for taking off its rigid motion "
                        "before decomposition (default: the layout's stable markers when the markers bear "
                        "rtedit's names; auto: the least-moving markers)")


def add_weights_option(p) -> None:
    p.add_argument("--weights", metavar="OUT.csv", default=None,
                   help="marker takes on rtedit's face (the layout's marker names, or an OpenFace track's 68 "
                        "landmarks): also write the result's fitted ARKit-style expression weights, one column "
                        "per shape and a row per frame, for any ARKit-compatible rig")


def check_weights_output(args, inputs: tuple, data) -> None:
    """Right after loading, before the work: ``--weights`` names a new .csv file (or ``--force``) and the
    markers sit on rtedit's face."""
    if getattr(args, "weights", None) is None:
        return
    from rtedit.face.regions import face_marker_vertices
    if Path(args.weights).suffix.lower() != ".csv":
        raise RteditError(f"{args.weights}: the expression weights are written as .csv")
    if not markers(data):
        raise RteditError("--weights is for marker takes on a face")
    if face_marker_vertices(data[0].names) is None:
        raise RteditError("--weights needs markers on rtedit's face: the layout's marker names (rtedit demo face's "
                          "markers.json) or an OpenFace track's 68 landmarks")
    from rtedit.face.ict import load_default_face
    units = load_default_face().units
    if data[0].units not in (units, "unknown"):
        raise RteditError(f"--weights: the markers are in {data[0].units}, the face in {units}")
    from rtedit.io.safe_write import check_output as check_path
    check_path(args.weights, force=args.force, inputs=tuple(inputs) + (args.output,))


def write_weights(args, result, inputs: tuple):
    """``--weights``: the result's expression weights per frame, fitted on the built-in face, as CSV.

    Returns the number of frames written, or ``None`` without ``--weights``.
    """
    if getattr(args, "weights", None) is None:
        return None
    from rtedit.decompose.features import fill_gaps
    from rtedit.face.expression_fit import ExpressionFitter, write_weights_csv
    from rtedit.face.ict import load_default_face
    from rtedit.face.regions import face_marker_vertices
    face = load_default_face()
    vertices = face_marker_vertices(result.names)
    stable = result.regions.get("stable")
    rigid = None
    if stable:
        rigid = np.zeros(result.n_points)
        rigid[list(stable)] = 1.0
    fitter = ExpressionFitter(face, vertices, rigid=stable or ())
    weights = fitter.fit(fill_gaps(result.positions), head_motion=True, rigid_weights=rigid)
    write_weights_csv(args.weights, fitter.names, weights, result.fps, force=args.force,
                      inputs=tuple(inputs) + (args.output,))
    return weights.shape[0]


def percent(text: str) -> float:
    """``--mix PERCENT``: the emotion's share in percent; returned as lambda (``PERCENT / 100``)."""
    r = numbers.RANGES["amount"]
    low, high = 100 * r.low, 100 * r.high
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not (value == value and low <= value <= high):
        raise argparse.ArgumentTypeError(f"must be a finite number from {low:g} to {high:g} (percent), got {text!r}")
    return value / 100.0


def markers(data) -> bool:
    """Every input is a marker take (a face)."""
    from rtedit.motion.point_motion import PointMotion
    return bool(data) and all(isinstance(d, PointMotion) and d.kind == "markers" for d in data)


def load(args, paths) -> list:
    """The inputs through the pipeline's loader (``--stable-markers`` is a setting: the pipeline applies it)."""
    from rtedit.pipeline import load_inputs
    return load_inputs(list(paths))


def stable_names(args) -> tuple:
    """``--stable-markers`` as :attr:`Preparation.stable_markers`: names, ``("auto",)``, or ``()`` when not given."""
    text = getattr(args, "stable_markers", None)
    if text is None:
        return ()
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not names:
        raise UsageError("--stable-markers: give auto or marker names separated by commas")
    return names


def projectable(data):
    """A marker take prepared as a model's takes were (head motion off), for projecting into a model."""
    if not markers([data]):
        return data
    from rtedit.decompose.marker_takes import join_takes
    return join_takes([data], names=("projected",))


def regions_summary(model) -> dict:
    """Region name -> marker names, for a model of marker takes (``{}`` otherwise)."""
    from rtedit.analysis.metrics import regions_of
    fd = model.data_
    if fd.representation != "markers":
        return {}
    names = fd.reference.names
    return {r: [names[i] for i in idx] for r, idx in regions_of(fd).items()}


def check_output(args, data) -> None:
    """The output type against the data: markers to .c3d, .trc or .npz."""
    ext = Path(args.output).suffix.lower()
    if markers(data) and ext not in MARKER_SUFFIXES:
        raise RteditError(f"{args.output}: markers are written as {', '.join(MARKER_SUFFIXES)}")


def run_face_transfer(args, data, inputs: tuple, spec) -> int:
    """``rtedit transfer BASE.c3d EMOTION.c3d``: the emotion component(s) of EMOTION on BASE (the paper's 7.1)."""
    from dataclasses import replace

    from rtedit import pipeline
    from rtedit.edit.face_emotion import edit_figures, translation
    from rtedit.edit.stack import EditStack
    for option, given in (("--style-neutral", args.style_neutral), ("--style-model", args.style_model),
                          ("--save-style", args.save_style)):
        if given:
            raise RteditError(f"{option} is for skeletons; for faces join the base and the emotion's take "
                              "(rtedit transfer BASE EMOTION)")
    check_output(args, data)
    if args.translate and args.timing != "base":
        raise RteditError("--translate keeps the base's timing: it cannot be used with --timing style")
    from rtedit.cli.method_commands import settings_from_args
    settings = settings_from_args(args, ranges=(None, args.style_range), transfer=spec)
    names = tuple(Path(p).name for p in inputs)
    fitted = numbers.fit_for_transfer(data, replace(settings, transfer=None) if args.translate else settings, names,
                                      args.component)
    model = fitted.model
    if args.translate:
        records, comps, scores = translation(model, spec.components, amount=spec.amount, frames=spec.frames,
                                             fade=spec.fade)
        settings = replace(settings, transfer=None)
        outcome = pipeline.produce(model, records, settings, data)
        a0, a1 = model.data_.frame_ranges[0]
        s = {"components": [c + 1 for c in comps], "style_scores": [float(v) for v in scores],
             "explained_variance": [float(v) for v in model.explained_variance_], "converged": model.converged_,
             "n_iter": model.n_iter_, "offsets": [r.amount for r in records],
             **edit_figures(model, outcome.edited.x[a0:a1], align_dof=spec.align_dof, band=spec.band),
             "timing": "base", "amount": float(spec.amount), "mix_percent": float(100 * spec.amount)}
        project = EditStack(records)
    else:
        outcome = pipeline.produce(model, (), settings, data)
        s = outcome.transfer.summary()
        project = EditStack([])
    s = {"mode": "translate" if args.translate else "replace", **s}
    usd_export.save_result(outcome.result, args.output, force=args.force, inputs=inputs)
    if write_weights(args, outcome.result, inputs) is not None:
        s["weights"] = args.weights
    if args.project:
        from rtedit.edit.project import Project, save_project
        save_project(Project(list(inputs), settings, project), args.project, force=args.force)
    s["output"] = args.output
    if args.json:
        print_json(s)
        return 0
    print_face_report(s, model.n_components_, names)
    if "weights" in s:
        print(f"expression weights written to {args.weights}")
    print(f"written to {args.output}")
    return 0


def print_face_report(s: dict, k: int, names: tuple) -> None:
    """The transfer's figures per face region, one line each."""
    comps = ", ".join(map(str, s["components"]))
    how = (f"moved by {', '.join(f'{v:+.2f}' for v in s['offsets'])} (standard deviations: {names[1]}'s mean level "
           f"minus {names[0]}'s)" if s["mode"] == "translate" else f"replaced by {names[1]}'s, time-warped")
    print(f"emotion component(s) {comps} of {k} (style scores {', '.join(f'{v:.2f}' for v in s['style_scores'])}) "
          f"{how}; mix {s['mix_percent']:g} % (lambda {s['amount']:g}); aligned on the {s['align_signal']}")
    units = s.get("units", "units")
    print(f"  {'region':10} {'base':>7} {'style':>7} {'result':>7}  {'share':>6}  "
          f"(RMS distance from the base's mean pose, {units}, in the head's frame)")
    for region, base in s["base"].items():
        share = s["moved_share"][region]
        shown = "    --" if share is None else f"{100 * share:5.0f}%"
        print(f"  {region:10} {base:7.3f} {s['style'][region]:7.3f} {s['result'][region]:7.3f}  {shown}")
