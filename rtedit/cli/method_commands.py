"""Subcommands of the method: decompose, transfer, edit, apply, analyze.

Components are numbered from 1 here and in JSON; the Python API counts from 0.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

from rtedit.errors import RteditError
from rtedit.motion.representations import REPRESENTATIONS


def _print_json(obj) -> None:
    json.dump(obj, sys.stdout, indent=2, default=float)
    sys.stdout.write("\n")


def _frame_range(text: str) -> tuple[int, int]:
    try:
        a, b = text.split(":")
        start, stop = int(a), int(b)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected START:END (frames, half-open), got {text!r}") from None
    if start < 0 or stop <= start:
        raise argparse.ArgumentTypeError(f"frame range {text!r} must have 0 <= START < END")
    return start, stop


def _components(text: str):
    if text == "auto":
        return "auto"
    try:
        comps = tuple(int(c) - 1 for c in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected component numbers like 2 or 2,3, or 'auto', got {text!r}") from None
    if any(c < 0 for c in comps):
        raise argparse.ArgumentTypeError("components are numbered from 1")
    return comps


def _add_decomposition_options(p, default_k: int | None) -> None:
    group = p.add_mutually_exclusive_group()
    group.add_argument("-k", "--components-count", dest="k", type=int, default=default_k, metavar="K",
                       help=f"number of components (default {default_k or 'from --variance'})")
    group.add_argument("--variance", type=float, default=None, metavar="V",
                       help="choose K as the smallest number holding this variance share (e.g. 0.95)")
    p.add_argument("--representation", choices=list(REPRESENTATIONS), default="points")
    p.add_argument("--seed", type=int, default=0, help="FastICA seed (default 0)")
    p.add_argument("--facing", choices=["auto", "clip", "frame", "none"], default="auto",
                   help="turn clips to a common facing: per clip, per frame, auto (per frame for turning clips)")
    p.add_argument("--keep-rest-pose", action="store_true", help="do not leave out a leading reference pose")
    p.add_argument("--no-retarget", action="store_true", help="do not put other clips on the base skeleton")


def _load_motions(paths):
    from rtedit.io import load
    return [load(p) for p in paths]


def _fit(args, paths, ranges=None):
    """Join and decompose; return the fitted model."""
    from rtedit.decompose import MotionICA
    from rtedit.decompose.features import features
    from rtedit.decompose.prepare import join
    from rtedit.motion.motion import Motion
    data = _load_motions(paths)
    if all(isinstance(d, Motion) for d in data):
        fd = join(data, representation=args.representation, names=tuple(Path(p).name for p in paths),
                  ranges=ranges, drop_rest_pose=not args.keep_rest_pose, retarget_to_base=not args.no_retarget,
                  facing=args.facing)
    elif len(data) == 1:
        fd = features(data[0])
    else:
        kinds = {getattr(d, "kind", "skeleton") for d in data}
        if "particles" in kinds:
            raise RteditError("particle motions cannot be joined: particles of two simulations do not correspond "
                              "(decompose one at a time)")
        raise RteditError("joining marker files is done after retargeting markers to one layout; "
                          "decompose one marker file at a time")
    k = args.k if args.variance is None else None
    model = MotionICA(k, variance=args.variance or 0.95, representation=args.representation,
                      random_state=args.seed)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model.fit(fd)
    for w in caught:
        print(f"rtedit: warning: {w.message}", file=sys.stderr)
    return model


def _model_summary(model) -> dict:
    from rtedit.decompose.style_scores import auto_components, style_scores
    fd = model.data_
    out = {"n_components": model.n_components_, "explained_variance": [float(v) for v in model.explained_variance_],
           "explained_variance_total": float(model.explained_variance_.sum()), "n_iter": model.n_iter_,
           "converged": model.converged_, "retries": model.retries_, "representation": fd.representation,
           "frames": fd.n_frames, "dims": fd.x.shape[1], "frame_ranges": [list(r) for r in fd.frame_ranges],
           "clips": list(fd.names)}
    if len(fd.frame_ranges) >= 2:
        scores = style_scores(model.sources_, fd.frame_ranges)
        out["style_scores"] = [float(s) for s in scores]
        out["suggested_style_components"] = [c + 1 for c in auto_components(scores)]
    return out


def add_decompose(sub) -> None:
    p = sub.add_parser("decompose", help="decompose motion(s) into independent components")
    p.add_argument("files", nargs="+", metavar="FILE")
    _add_decomposition_options(p, default_k=None)
    p.add_argument("-o", "--output", metavar="MODEL.npz", help="write the model")
    p.add_argument("--force", action="store_true", help="overwrite an existing output")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=run_decompose)


def run_decompose(args) -> int:
    if args.k is None and args.variance is None:
        args.variance = 0.95
    if args.output and Path(args.output).suffix.lower() != ".npz":
        raise RteditError(f"{args.output}: a model is written as .npz")
    model = _fit(args, args.files)
    if args.output:
        from rtedit.decompose.model_file import save_model
        save_model(model, args.output, force=args.force, inputs=tuple(args.files))
    s = _model_summary(model)
    if args.json:
        _print_json(s)
        return 0
    print(f"{s['n_components']} components ({s['representation']}, {s['frames']} frames x {s['dims']} dims) "
          f"hold {100 * s['explained_variance_total']:.1f} % of the variance; FastICA "
          f"{'converged' if s['converged'] else 'did NOT converge'} in {s['n_iter']} iterations")
    for name, (a, b) in zip(s["clips"], s["frame_ranges"]):
        print(f"  frames {a}:{b}  {name}")
    print(f"{'component':>9} {'variance %':>10}" + (f" {'style score':>11}" if "style_scores" in s else ""))
    for i, v in enumerate(s["explained_variance"]):
        row = f"{i + 1:9d} {100 * v:10.1f}"
        if "style_scores" in s:
            mark = "  <- style" if i + 1 in s["suggested_style_components"] else ""
            row += f" {s['style_scores'][i]:11.2f}{mark}"
        print(row)
    if args.output:
        print(f"model written to {args.output}")
    return 0


def add_transfer(sub) -> None:
    p = sub.add_parser("transfer", help="transfer style from STYLE onto BASE (the paper's Section 6)")
    p.add_argument("base", metavar="BASE.bvh")
    p.add_argument("style", metavar="STYLE.bvh")
    _add_decomposition_options(p, default_k=5)
    p.add_argument("--component", type=_components, default="auto", metavar="N[,N...]|auto",
                   help="style component(s), numbered from 1 (default auto: see the style scores)")
    p.add_argument("--align-dof", default="LeftUpLeg:Xrotation", metavar="JOINT:CHANNEL",
                   help="degree of freedom for time warping (default LeftUpLeg:Xrotation)")
    p.add_argument("--timing", choices=["base", "style"], default="base")
    p.add_argument("--range", type=_frame_range, default=None, metavar="START:END",
                   help="frames (of the motion whose timing is kept) the transfer holds in")
    p.add_argument("--style-range", type=_frame_range, default=None, metavar="START:END",
                   help="use only these frames of the style clip")
    p.add_argument("--amount", type=float, default=1.0, metavar="LAMBDA",
                   help="interpolation from base (0) to stylised (1); default 1")
    p.add_argument("--band", type=int, default=None, help="DTW window in frames")
    p.add_argument("--no-filter", action="store_true", help="no low-pass filter")
    p.add_argument("--cutoff", type=float, default=6.0, metavar="HZ", help="low-pass cutoff (default 6 Hz)")
    p.add_argument("--foot-ik", action="store_true", help="pin the feet during the base's contacts")
    p.add_argument("--pure", action="store_true", help="the paper's pure reconstruction (drop the PCA residual)")
    p.add_argument("-o", "--output", required=True, metavar="OUT.bvh")
    p.add_argument("--project", metavar="PROJECT.json", help="also save the transfer as a project")
    p.add_argument("--force", action="store_true")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=run_transfer)


def run_transfer(args) -> int:
    from rtedit.edit.postprocess import PostOptions
    from rtedit.edit.transfer import TransferSpec, stylise
    from rtedit.io.bvh_reader import read_bvh_file
    from rtedit.io.bvh_writer import write_bvh
    from rtedit.io.safe_write import check_output
    if Path(args.output).suffix.lower() != ".bvh":
        raise RteditError(f"{args.output}: the transfer writes a .bvh file")
    inputs = (args.base, args.style)
    check_output(args.output, force=args.force, inputs=inputs)
    if args.k is None:
        args.variance = args.variance or 0.95
    spec = TransferSpec(components=args.component, align_dof=args.align_dof, timing=args.timing, frames=args.range,
                        amount=args.amount, band=args.band, pure=args.pure,
                        post=PostOptions(filter=not args.no_filter, cutoff=args.cutoff, foot_ik=args.foot_ik))
    model = _fit(args, list(inputs), ranges=[None, args.style_range])
    result = stylise(model, spec)
    frame_time = read_bvh_file(args.base).frame_time_text if args.timing == "base" else None
    write_bvh(result.motion, args.output, frame_time=frame_time, force=args.force, inputs=inputs)
    if args.project:
        from rtedit.edit.project import Project, save_project
        save_project(Project(list(inputs), [None, args.style_range], _decomposition_dict(args, model),
                             transfer=spec), args.project, force=args.force)
    s = result.summary()
    s["output"] = args.output
    if args.json:
        _print_json(s)
        return 0
    rep = s
    print(f"style component(s) {', '.join(map(str, s['components']))} of {model.n_components_} "
          f"(scores {', '.join(f'{v:.2f}' for v in s['style_scores'])})")
    for key, label in (("trunk_lean", "trunk lean"), ("knee_flexion", "knee flexion")):
        print(f"  {label:13} base {rep['base'][key]:6.1f}  style {rep['style'][key]:6.1f}  result "
              f"{rep['result'][key]:6.1f} deg  ({100 * rep['moved_share'][key]:.0f} % of the way)")
    print(f"  bone length error {100 * rep['bone_length_error_before']:.2f} % before, "
          f"{100 * rep['bone_length_error_after']:.4f} % after")
    print(f"  foot slide {rep['foot_slide_before']['cm_per_s']:.1f} cm/s before clean-up, "
          f"{rep['foot_slide_after']['cm_per_s']:.1f} cm/s after (base {rep['foot_slide_base']['cm_per_s']:.1f})")
    print(f"written to {args.output}")
    return 0


def _decomposition_dict(args, model) -> dict:
    return {"n_components": model.n_components_, "variance": args.variance, "representation": args.representation,
            "seed": args.seed, "facing": args.facing, "drop_rest_pose": not args.keep_rest_pose,
            "retarget": not args.no_retarget}


class _Ordered(argparse.Action):
    """Collects edit options in the order given (each is repeatable)."""

    def __call__(self, parser, namespace, values, option_string=None):
        ops = getattr(namespace, "ops", None) or []
        ops.append((self.dest, values))
        namespace.ops = ops


def add_edit(sub) -> None:
    p = sub.add_parser("edit", help="edit a motion's components (scale, zero, translate, replace)")
    p.add_argument("file", metavar="FILE")
    p.add_argument("--model", metavar="MODEL.npz", help="project FILE into this model instead of decomposing it")
    _add_decomposition_options(p, default_k=5)
    for name, meta, text in (("scale", "I:A", "scale component I by A"), ("zero", "I", "zero component I"),
                             ("translate", "I:C", "add C standard deviations to component I"),
                             ("replace", "I:SRC_START:SRC_END:DST_START", "copy frames of component I"),
                             ("range", "START:END", "limit the operations that follow to these frames")):
        p.add_argument(f"--{name}", dest=name, action=_Ordered, metavar=meta, help=text, default=None)
    p.add_argument("--fade", type=float, default=0.2, help="cross-fade at range ends, seconds (default 0.2)")
    p.add_argument("--pure", action="store_true", help="the paper's pure reconstruction (drop the PCA residual)")
    p.add_argument("-o", "--output", required=True, metavar="OUT")
    p.add_argument("--project", metavar="PROJECT.json", help="also save the edits as a project")
    p.add_argument("--force", action="store_true")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=run_edit, ops=[])


def _parse_ops(ops, fade: float):
    from rtedit.edit.operations import Replace, Scale, Translate
    records, frames = [], None

    def parts(text, n, what):
        bits = text.split(":")
        if len(bits) != n:
            raise RteditError(f"--{what} expects {n} numbers separated by ':', got {text!r}")
        return bits

    for kind, text in ops:
        try:
            if kind == "range":
                frames = _frame_range(text)
            elif kind == "zero":
                records.append(Scale(int(text) - 1, 0.0, frames, fade))
            elif kind == "scale":
                i, a = parts(text, 2, kind)
                records.append(Scale(int(i) - 1, float(a), frames, fade))
            elif kind == "translate":
                i, c = parts(text, 2, kind)
                records.append(Translate(int(i) - 1, float(c), frames, fade))
            elif kind == "replace":
                i, s0, s1, d0 = parts(text, 4, kind)
                records.append(Replace(int(i) - 1, (int(s0), int(s1)), int(d0), fade))
        except (ValueError, argparse.ArgumentTypeError) as e:
            raise RteditError(f"--{kind} {text}: {e}") from None
    return records


def run_edit(args) -> int:
    from rtedit.edit.result import clip_result
    from rtedit.edit.stack import EditStack
    from rtedit.io import load
    from rtedit.io.safe_write import check_output
    ext = Path(args.output).suffix.lower()
    if ext not in (".bvh", ".npz", ".trc"):
        raise RteditError(f"{args.output}: write .bvh (skeletons), .npz or .trc (points)")
    inputs = (args.file,) + ((args.model,) if args.model else ())
    check_output(args.output, force=args.force, inputs=inputs)
    stack = EditStack(_parse_ops(args.ops, args.fade))
    if args.model:
        from rtedit.decompose.model_file import load_model
        from rtedit.decompose.project_into import project_into
        model = project_into(load_model(args.model), load(args.file))
    else:
        model = _fit(args, [args.file])
    for r in stack.records:  # check every record against the model before writing anything
        if getattr(r, "component", 0) >= model.n_components_:
            raise RteditError(f"component {r.component + 1} does not exist (the model has {model.n_components_})")
    edited = stack.replay(model, pure=args.pure)
    original = load(args.file)
    result = original if not stack.records else clip_result(model, edited.x, 0)
    _write_result(result, args.output, model, edited, force=args.force, inputs=inputs)
    if args.project and not args.model:
        from rtedit.edit.project import Project, save_project
        save_project(Project([args.file], None, _decomposition_dict(args, model), stack, pure=args.pure),
                     args.project, force=args.force)
    summary = {"output": args.output, "operations": [r.to_dict() for r in stack.records],
               "n_components": model.n_components_}
    if args.json:
        _print_json(summary)
    else:
        print(f"{len(stack.records)} operation(s) on {model.n_components_} components; written to {args.output}")
    return 0


def _write_result(result, path, model, edited, *, force, inputs):
    from rtedit.motion.motion import Motion
    ext = Path(path).suffix.lower()
    if isinstance(result, Motion):
        if ext == ".bvh":
            from rtedit.io.bvh_reader import read_bvh_file
            from rtedit.io.bvh_writer import write_bvh
            frame_time = read_bvh_file(inputs[0]).frame_time_text if str(inputs[0]).lower().endswith(".bvh") else None
            write_bvh(result, path, frame_time=frame_time, force=force, inputs=inputs)
        elif ext == ".npz":
            _write_npz(result, path, model, edited, force=force, inputs=inputs)
        else:
            raise RteditError(f"{path}: a skeletal motion is written as .bvh or .npz")
        return
    if ext == ".trc":
        from rtedit.io.point_files import write_trc
        write_trc(result, path, force=force, inputs=inputs)
    elif ext == ".npz":
        from rtedit.io.point_files import write_npz_points
        write_npz_points(result, path, force=force, inputs=inputs)
    else:
        raise RteditError(f"{path}: point data are written as .npz or .trc")


def _write_npz(result, path, model, edited, *, force, inputs):
    """Positions of the result, its edited sources and the model, in one rtedit-model/1 file."""
    import numpy as np

    from rtedit.decompose.model_file import save_model
    from rtedit.motion.kinematics import positions
    extra = {"result_positions": positions(result), "result_fps": np.array(result.fps),
             "edited_sources": edited.sources}
    save_model(model, path, force=force, inputs=inputs, extra=extra)


def add_apply(sub) -> None:
    p = sub.add_parser("apply", help="replay a project file and write its result")
    p.add_argument("project", metavar="PROJECT.json")
    p.add_argument("-o", "--output", required=True, metavar="OUT")
    p.add_argument("--force", action="store_true")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=run_apply)


def run_apply(args) -> int:
    from rtedit.edit.project import build, load_project
    from rtedit.io.safe_write import check_output
    project = load_project(args.project)
    inputs = tuple(project.inputs) + (args.project,)
    check_output(args.output, force=args.force, inputs=inputs)
    from rtedit.decompose.model_file import load_model
    model, edited, result, figures = build(project, load_model=load_model)
    _write_result(result, args.output, model, edited, force=args.force, inputs=inputs)
    if args.json:
        _print_json({"output": args.output, "operations": project.edits.to_list(), **figures})
    else:
        print(f"project replayed ({len(project.edits.records)} edit(s)"
              f"{', transfer' if project.transfer else ''}); written to {args.output}")
    return 0


def add_analyze(sub) -> None:
    p = sub.add_parser("analyze", help="the paper's numeric reading of components (4.3) and representations (4.2)")
    p.add_argument("files", nargs="+", metavar="FILE")
    _add_decomposition_options(p, default_k=5)
    p.add_argument("--representations", action="store_true",
                   help="compare points, quaternions, Euler angles and expmap on these clips")
    p.add_argument("--plot", metavar="OUT.png", help="bar charts (Fig. 2) and component curves (Fig. 3)")
    p.add_argument("--force", action="store_true")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=run_analyze)


def run_analyze(args) -> int:
    from rtedit.analysis.metrics import component_table, representation_table
    if args.plot:
        from rtedit.io.safe_write import check_output
        check_output(args.plot, force=args.force, inputs=tuple(args.files))
    model = _fit(args, args.files)
    out = {"components": component_table(model), **{k: v for k, v in _model_summary(model).items()
                                                     if k in ("frame_ranges", "clips", "n_components")}}
    if args.representations:
        out["representations"] = representation_table(_load_motions(args.files), model.n_components_, args.seed)
    if args.plot:
        from rtedit.analysis.plots import plot_analysis
        plot_analysis(model, out["components"], args.plot, force=args.force)
    if args.json:
        _print_json(out)
        return 0
    rows = out["components"]
    keys = [k for k in rows[0] if k not in ("component", "style")]
    print("component " + " ".join(f"{k:>22}" for k in keys))
    for r in rows:
        mark = " *" if r.get("style") else "  "
        print(f"{r['component']:7d}{mark} " + " ".join(f"{r[k]:22.4f}" for k in keys))
    if any(r.get("style") for r in rows):
        print("* style components (auto); d_region uses them as the emotion subset E (Eq. 5)")
    if args.representations:
        print(f"\n{'representation':15} {'recon. error':>12} {'bone drift':>11} {'jerk':>10}  (share of height)")
        for r in out["representations"]:
            print(f"{r['representation']:15} {r['reconstruction_error']:12.4f} {r['bone_length_drift']:11.4f} "
                  f"{r['jerk']:10.2f}")
    if args.plot:
        print(f"plot written to {args.plot}")
    return 0


REGISTRY = [add_decompose, add_transfer, add_edit, add_apply, add_analyze]
