"""Subcommands of the method: decompose, transfer, edit, apply, analyze.

Components are numbered from 1 here and in JSON; the Python API counts from 0.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from rtedit.cli import face_commands, numbers, particle_commands, usd_scene
from rtedit.cli.joint_maps import add_joint_map_option, joint_map_from_args
from rtedit.cli.output import output_shown, print_json, print_warnings
from rtedit.cli.usage import UsageError
from rtedit.errors import RteditError
from rtedit.io import USD
from rtedit.motion.representations import REPRESENTATIONS
from rtedit.render import usd_export


def _add_decomposition_options(p, default_k: int | None) -> None:
    group = p.add_mutually_exclusive_group()
    group.add_argument("-k", "--components-count", dest="k", type=numbers.number("k"), default=default_k, metavar="K",
                       help=f"number of components (default {default_k or 'from --variance'})")
    group.add_argument("--variance", type=numbers.number("variance"), default=None, metavar="V",
                       help="choose K as the smallest number holding this variance share (e.g. 0.95)")
    p.add_argument("--representation", choices=list(REPRESENTATIONS), default="points")
    p.add_argument("--seed", type=numbers.number("seed"), default=0, help="FastICA seed (default 0)")
    p.add_argument("--facing", choices=["auto", "clip", "frame", "none"], default="auto",
                   help="turn clips to a common facing: per clip, per frame, auto (per frame for turning clips)")
    p.add_argument("--keep-rest-pose", action="store_true", help="do not leave out a leading reference pose")
    p.add_argument("--no-retarget", action="store_true", help="do not put other clips on the base skeleton")
    p.add_argument("--loop", type=numbers.number("loop"), default=1, metavar="N",
                   help="tile the base (first) clip, a looped cycle, to N cycles (default 1: as it is)")
    add_joint_map_option(p)
    face_commands.add_stable_option(p)
    particle_commands.add_attributes_option(p)


SHARE_MIN_DEGREES = 3.0
"""Below this difference between style and base (or neutral), a share of the way says nothing."""


def feet_text(report: dict) -> str:
    """One line on the feet: slide before and after clean-up (or that it was off), ground and knees."""
    slide = {k: report[f"foot_slide_{k}"]["cm_per_s"] for k in ("base", "before", "after")}
    feet = report["feet"]
    if report["foot_clean_up"]:
        text = f"foot slide {slide['before']:.1f} cm/s before clean-up, {slide['after']:.1f} after"
    else:
        text = f"foot slide {slide['after']:.1f} cm/s (clean-up off)"
    cm = slide["after"] / report["foot_slide_after"]["units_per_s"] if report["foot_slide_after"]["units_per_s"] else None
    ground = f"{round(feet['lowest'] * cm, 1) + 0.0:+.1f} cm" if cm else f"{feet['lowest']:+.3g} units"
    return (f"{text} (base {slide['base']:.1f}; cm for a 1.7 m body); lowest foot {ground} from the base's ground; "
            f"fastest knee {feet['knee_speed']:.0f} deg/s (base {feet['knee_speed_base']:.0f})")


def _post_options(p) -> None:
    p.add_argument("--no-filter", action="store_true", help="no low-pass filter")
    p.add_argument("--cutoff", type=numbers.number("cutoff"), default=6.0, metavar="HZ",
                   help="low-pass cutoff, below half the frame rate (default 6 Hz)")
    p.add_argument("--foot-ik", action=argparse.BooleanOptionalAction, default=True,
                   help="foot clean-up: pin the feet during the base's contacts and keep them above its ground "
                        "(on by default; --no-foot-ik turns it off)")
    p.add_argument("--pure", action="store_true", help="the paper's pure reconstruction (drop the PCA residual)")


def settings_from_args(args, *, ranges=(), transfer=None):
    """The one :class:`~rtedit.edit.settings.Settings` the options describe."""
    from rtedit.edit.postprocess import PostOptions
    from rtedit.edit.settings import Decomposition, Preparation, Settings
    post = PostOptions(filter=not getattr(args, "no_filter", False), cutoff=getattr(args, "cutoff", 6.0),
                       foot_ik=getattr(args, "foot_ik", True))
    settings = Settings(
        prepare=Preparation(facing=args.facing, drop_rest_pose=not args.keep_rest_pose,
                            retarget=not args.no_retarget, frames=tuple(ranges),
                            loops=(args.loop,) if args.loop > 1 else (),
                            stable_markers=face_commands.stable_names(args)),
        decomposition=Decomposition(args.k if args.variance is None else None, args.variance or 0.95,
                                    args.representation, args.seed, tuple(getattr(args, "attributes", ()))),
        transfer=transfer, post=post, pure=getattr(args, "pure", False),
        joint_map=tuple(sorted(joint_map_from_args(args).items())))
    settings.check()
    return settings


def _fit(args, data, settings, names):
    """Join and decompose through the pipeline; warnings go to stderr."""
    fitted = numbers.fit(data, settings, names)
    print_warnings(fitted.warnings)
    return fitted.model


def _check_cutoff(args, data, paths) -> None:
    """Right after loading: the filter's cutoff against the base clip's frame rate."""
    from rtedit.motion.motion import Motion
    if not args.no_filter and data and isinstance(data[0], Motion):
        numbers.check_cutoff(args.cutoff, data[0], Path(paths[0]).name)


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
    out.update(particle_commands.summary(model))
    return out


def add_decompose(sub) -> None:
    p = sub.add_parser("decompose", help="decompose motion(s) into independent components")
    p.add_argument("files", nargs="+", metavar="FILE")
    _add_decomposition_options(p, default_k=None)
    p.add_argument("-o", "--output", metavar="MODEL.npz",
                   help="write the model (.npz), or its reconstruction as a USD scene (.usd, .usda, .usdc)")
    p.add_argument("--force", action="store_true", help="overwrite an existing output")
    p.add_argument("--json", action="store_true")
    usd_scene.add_components_option(p)
    p.set_defaults(run=run_decompose)


def run_decompose(args) -> int:
    if args.k is None and args.variance is None:
        args.variance = 0.95
    if args.output and Path(args.output).suffix.lower() not in (".npz", *USD):
        raise RteditError(f"{args.output}: a model is written as .npz (its reconstruction as .usd)")
    if args.components and not args.output:
        raise RteditError("--components writes the component motions to the output: give -o SCENE.usd")
    if args.output:
        usd_scene.check_components_output(args)
        from rtedit.io.safe_write import check_output
        check_output(args.output, force=args.force, inputs=tuple(args.files))  # before the fit
    model = _fit(args, face_commands.load(args, args.files), settings_from_args(args), _names(args.files))
    if args.output and Path(args.output).suffix.lower() in USD:
        usd_export.save_model_scene(model, args.output, components=args.components, force=args.force,
                             inputs=tuple(args.files))
    elif args.output:
        from rtedit.decompose.model_file import save_model
        save_model(model, args.output, force=args.force, inputs=tuple(args.files))
    s = _model_summary(model)
    if args.json:
        print_json(s)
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
    particle_commands.print_features(s)
    if args.output:
        print(f"model written to {args.output}")
    return 0


def add_transfer(sub) -> None:
    p = sub.add_parser("transfer", help="transfer style from STYLE onto BASE (the paper's Section 6)")
    p.add_argument("base", metavar="BASE.bvh")
    p.add_argument("style", metavar="STYLE.bvh", nargs="?", default=None,
                   help="the style clip (not with --style-model)")
    _add_decomposition_options(p, default_k=5)
    p.add_argument("--style-neutral", metavar="NEUTRAL.bvh", default=None,
                   help="learn the style from NEUTRAL and STYLE, the same content without and with the style, and "
                        "give it to BASE (of any content or skeleton) by projection")
    p.add_argument("--style-model", metavar="STYLE.npz", default=None,
                   help="give BASE a style saved with --save-style (no STYLE file; its decomposition is the file's)")
    p.add_argument("--save-style", metavar="STYLE.npz", default=None,
                   help="with --style-neutral: also save the learned style, for --style-model")
    p.add_argument("--component", type=numbers.components, default="auto", metavar="N[,N...]|auto",
                   help="style component(s), numbered from 1 (default auto: see the style scores; a learned "
                        "style takes every component, or those it was saved with)")
    p.add_argument("--align-dof", default="left_thigh", metavar="left_thigh|right_thigh|JOINT:CHANNEL",
                   help="signal for time warping: the thigh's angle in the body's sagittal plane (default "
                        "left_thigh, the same on every rig) or one BVH channel, e.g. LeftUpLeg:Xrotation; for "
                        "marker takes the jaw opening (jaw, the default) or the distance of two markers, "
                        "MARKER:MARKER")
    p.add_argument("--timing", choices=["base", "style"], default="base")
    p.add_argument("--range", type=numbers.frame_range, default=None, metavar="START:END",
                   help="frames (of the motion whose timing is kept) the transfer holds in")
    p.add_argument("--style-range", type=numbers.frame_range, default=None, metavar="START:END",
                   help="use only these frames of the style clip")
    p.add_argument("--amount", type=numbers.number("amount"), default=None, metavar="LAMBDA",
                   help="interpolation from base (0) to stylised (1), -10 to 10; default 1")
    p.add_argument("--mix", type=face_commands.percent, default=None, metavar="PERCENT",
                   help="the style's share in percent, the same as --amount PERCENT/100 (faces: neutral 70 %% + "
                        "sad 30 %% is --mix 30 with BASE the neutral take)")
    p.add_argument("--translate", action="store_true",
                   help="marker takes: move BASE's emotion component(s) by the difference of their mean levels in "
                        "STYLE and BASE (the paper's Fig. 6) instead of replacing them by STYLE's, time-warped")
    p.add_argument("--band", type=numbers.number("band"), default=None, metavar="N", help="DTW window in frames")
    _post_options(p)
    p.add_argument("-o", "--output", required=True, metavar="OUT.bvh")
    p.add_argument("--project", metavar="PROJECT.json", help="also save the transfer as a project")
    face_commands.add_weights_option(p)
    p.add_argument("--force", action="store_true")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=run_transfer)


def _check_style_options(args) -> None:
    """A style clip, a neutral or a style file: the combinations that mean something, one line otherwise."""
    if args.style_neutral and args.style_model:
        raise UsageError("--style-neutral and --style-model exclude each other: learn a style from a neutral, "
                          "or give a saved one")
    if args.style_model and args.style:
        raise UsageError(f"{args.style}: give no STYLE file with --style-model (the style file holds the style)")
    if not args.style_model and not args.style:
        raise UsageError("STYLE.bvh is missing (or give a saved style with --style-model)")
    if args.save_style and not args.style_neutral:
        raise UsageError("--save-style needs --style-neutral: a style is learned from a neutral and a style clip")
    if args.save_style and Path(args.save_style).suffix.lower() != ".npz":
        raise UsageError(f"{args.save_style}: a style is written as .npz")
    if args.style_model and args.style_range is not None:
        raise UsageError("--style-range cannot be used with --style-model: the style's frames were chosen when "
                          "it was learned")
    if (args.style_neutral or args.style_model) and args.timing != "base":
        raise UsageError("--timing style cannot be used with a learned style: the result keeps the base's timing "
                          "(the style clip may be of another content)")


def run_transfer(args) -> int:
    from rtedit import pipeline
    from rtedit.edit.transfer import TransferSpec
    from rtedit.io import save
    from rtedit.io.safe_write import check_output
    _check_style_options(args)
    if args.amount is not None and args.mix is not None:
        raise RteditError("--amount and --mix say the same (--mix P is --amount P/100): give one")
    amount = args.mix if args.mix is not None else 1.0 if args.amount is None else args.amount
    if Path(args.output).suffix.lower() not in (".bvh", ".ply") + face_commands.MARKER_SUFFIXES:
        raise RteditError(f"{args.output}: the transfer writes a .bvh or .usd file (or .c3d, .trc, .npz for markers, "
                          ".npz or .ply for particles)")
    inputs = tuple(p for p in (args.base, args.style, args.style_neutral) if p)
    check_output(args.output, force=args.force, inputs=inputs + ((args.style_model,) if args.style_model else ()))
    if args.save_style:
        check_output(args.save_style, force=args.force, inputs=inputs + (args.output,))
    style_model = str(Path(args.style_model).resolve()) if args.style_model else None
    spec = TransferSpec(components=args.component, align_dof=args.align_dof, timing=args.timing, frames=args.range,
                        amount=amount, band=args.band, neutral=bool(args.style_neutral), style_model=style_model)
    data = face_commands.load(args, inputs)
    face_commands.check_weights_output(args, inputs, data)
    _check_transfer_frames(args, data, inputs)
    if particle_commands.particles(data):
        return particle_commands.run_particle_transfer(args, data, inputs, spec)
    if face_commands.markers(data):
        return face_commands.run_face_transfer(args, data, inputs, spec)
    if Path(args.output).suffix.lower() not in (".bvh", *USD):
        raise RteditError(f"{args.output}: the transfer writes a .bvh or .usd file")
    if args.translate:
        raise RteditError("--translate is for marker takes (faces); a skeleton's style is replaced (6.8)")
    settings = settings_from_args(args, ranges=(None, args.style_range) if args.style else (), transfer=spec)
    _check_cutoff(args, data, inputs)
    fitted = numbers.fit_for_transfer(data, settings, _names(inputs), args.component)
    model = fitted.model
    outcome = pipeline.produce(model, (), settings, data, style=fitted.style)
    result = outcome.transfer
    save(result.motion, args.output, force=args.force, inputs=inputs)
    if args.save_style:
        from rtedit.edit.style_model import save_style
        save_style(fitted.style, args.save_style, force=args.force, inputs=inputs)
    if args.project:
        from rtedit.edit.project import Project, save_project
        save_project(Project(list(inputs), settings), args.project, force=args.force)
    s = result.summary()
    s["output"] = args.output
    if fitted.style is not None:
        s["learned_from"] = list(fitted.style.names)
        if args.save_style:
            s["style_saved"] = args.save_style
    if args.json:
        print_json(s)
        return 0
    rep = s
    print(f"style component(s) {', '.join(map(str, s['components']))} of {model.n_components_} "
          f"(scores {', '.join(f'{v:.2f}' for v in s['style_scores'])})"
          + (f"; learned from {' and '.join(s['learned_from'])}" if "learned_from" in s else ""))
    for key, label in (("trunk_lean", "trunk lean"), ("knee_flexion", "knee flexion")):
        start = rep["neutral" if "neutral" in rep else "base"][key]
        share = (f"{round(100 * rep['moved_share'][key]) + 0:.0f} % of " + ("the style's change" if "neutral" in rep
                                                                  else "the way")
                 if abs(rep["style"][key] - start) >= SHARE_MIN_DEGREES
                 else f"the style differs by under {SHARE_MIN_DEGREES:g} deg: no share")
        neutral = f"  neutral {rep['neutral'][key]:6.1f}" if "neutral" in rep else ""
        print(f"  {label:13} base {rep['base'][key]:6.1f}{neutral}  style {rep['style'][key]:6.1f}  result "
              f"{rep['result'][key]:6.1f} deg  ({share})")
    print(f"  bone length error {100 * rep['bone_length_error_before']:.2f} % before, "
          f"{100 * rep['bone_length_error_after']:.4f} % after")
    print("  " + feet_text(rep))
    if args.save_style:
        print(f"style written to {args.save_style}")
    print(f"written to {output_shown(args.output, result.motion.n_frames)}")
    return 0


def _check_transfer_frames(args, data, inputs) -> None:
    """Right after loading: --style-range inside the style clip, --range inside the clip whose timing is kept."""
    base, style = Path(inputs[0]).name, Path(args.style or "").name
    if args.style_range is not None:
        numbers.check_frames("--style-range", args.style_range, data[1].n_frames, style)
    if args.range is not None:
        if args.timing == "base":
            tiled = (data[0].n_frames - 1) * args.loop + 1 if args.loop > 1 else data[0].n_frames
            numbers.check_frames("--range", args.range, tiled,
                                 base if args.loop == 1 else f"{base} tiled to {args.loop} cycles")
        elif args.style_range is not None:
            a, b = args.style_range
            numbers.check_frames("--range", args.range, b, f"the --style-range of {style}", start=a)
        else:
            numbers.check_frames("--range", args.range, data[1].n_frames, style)


def _names(paths) -> tuple:
    return tuple(Path(p).name for p in paths)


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
    for name, meta, kind, text in (
            ("scale", "I:A[@F]", numbers.scale, "scale component I by A (0 mutes; |A| <= 1000); with @F about "
             "frame F, which stays as it was: u' = u(F) + A (u - u(F))"),
            ("zero", "I", numbers.component, "zero component I"),
            ("translate", "I:C", numbers.translate, "add C standard deviations to component I (|C| <= 1000)"),
            ("replace", "I:SRC_START:SRC_END:DST_START", numbers.replace, "copy frames of component I"),
            ("range", "START:END", numbers.frame_range, "limit the operations that follow to these frames")):
        p.add_argument(f"--{name}", dest=name, action=_Ordered, type=kind, metavar=meta, help=text, default=None)
    p.add_argument("--fade", type=numbers.number("fade"), default=0.2,
                   help="cross-fade at range ends, seconds (default 0.2)")
    _post_options(p)
    p.add_argument("-o", "--output", required=True, metavar="OUT")
    p.add_argument("--project", metavar="PROJECT.json", help="also save the edits as a project")
    face_commands.add_weights_option(p)
    p.add_argument("--force", action="store_true")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=run_edit, ops=[])


def _parse_ops(ops, fade: float) -> list:
    """The edit records of the parsed options, each with the option as written (for messages)."""
    from rtedit.edit.operations import Replace, Scale, Translate
    out, frames = [], None
    if ops and ops[-1][0] == "range":
        raise UsageError(f"--range {ops[-1][1][0]}:{ops[-1][1][1]} comes after every operation and limits none: "
                         "put it before the operations it limits")
    for kind, v in ops:
        if kind == "range":
            frames = v
            continue
        if kind == "zero":
            record, text = Scale(v - 1, 0.0, frames, fade), f"{v}"
        elif kind == "scale":
            record = Scale(v[0] - 1, v[1], frames, fade, anchor=v[2])
            text = f"{v[0]}:{v[1]:g}" + ("" if v[2] is None else f"@{v[2]}")
        elif kind == "translate":
            record, text = Translate(v[0] - 1, v[1], frames, fade), f"{v[0]}:{v[1]:g}"
        else:
            record, text = Replace(v[0] - 1, (v[1], v[2]), v[3], fade), ":".join(map(str, v))
        out.append((record, f"--{kind}", text))
    return out


def _check_ops(ops, model, name: str, file_frames: int) -> None:
    """After fitting: components the model has; ranges and copies inside the decomposed clip.

    Edit frames count the decomposed rows: without a leading reference pose
    that preparation left out, one fewer than the file has.
    """
    from rtedit.edit.operations import Replace
    n, k = model.sources_.shape
    what = name if n == file_frames else f"{name} as decomposed ({file_frames - n} leading frame(s) left out)"
    for record, option, text in ops:
        numbers.check_component(option, text, record.component + 1, k)
        if isinstance(record, Replace):
            (s0, s1), d0 = record.source, record.target
            numbers.check_frames(f"{option} {text}: source", (s0, s1), n, what)
            if d0 + (s1 - s0) > n:
                raise RteditError(f"{option} {text}: the {s1 - s0} frames copied onto frame {d0} would end at "
                                  f"frame {d0 + s1 - s0}, past the end of {what} (frames 0:{n})")
        elif record.frames is not None:
            a, b = record.frames
            if b > n:
                raise RteditError(f"--range {a}:{b} (for {option} {text}) is outside {what}: it has frames 0:{n}")
        if getattr(record, "anchor", None) is not None and record.anchor >= n:
            raise RteditError(f"{option} {text}: frame {record.anchor} is outside {what}: it has frames 0:{n}")


def run_edit(args) -> int:
    from rtedit import pipeline
    from rtedit.io.safe_write import check_output
    ext = Path(args.output).suffix.lower()
    if ext not in (".bvh", ".npz", ".trc", ".c3d", ".ply", *USD):
        raise RteditError(f"{args.output}: write .bvh (skeletons), .npz, .trc or .c3d (points), .ply (particles), "
                          ".usd (any)")
    inputs = (args.file,) + ((args.model,) if args.model else ())
    check_output(args.output, force=args.force, inputs=inputs)
    ops = _parse_ops(args.ops, args.fade)
    records = [r for r, _, _ in ops]
    settings = settings_from_args(args)
    data = face_commands.load(args, [args.file])
    face_commands.check_output(args, data)
    face_commands.check_weights_output(args, inputs, data)
    if records:
        _check_cutoff(args, data, [args.file])
    if args.model:
        from rtedit.decompose.model_file import load_model
        from rtedit.decompose.project_into import project_into
        model = project_into(load_model(args.model), face_commands.projectable(data[0]))
    else:
        model = _fit(args, data, settings, _names([args.file]))
    _check_ops(ops, model, Path(args.file).name, data[0].n_frames)
    outcome = pipeline.produce(model, records, settings, data)
    usd_export.save_result(outcome.result, args.output, force=args.force, inputs=inputs)
    if args.project and not args.model:
        from rtedit.edit.project import Project, save_project
        from rtedit.edit.stack import EditStack
        save_project(Project([args.file], settings, EditStack(records)), args.project, force=args.force)
    summary = {"output": args.output, "operations": [r.to_dict() for r in records],
               "n_components": model.n_components_, **particle_commands.edit_figures(model, outcome)}
    if face_commands.write_weights(args, outcome.result, inputs) is not None:
        summary["weights"] = args.weights
    if args.json:
        print_json(summary)
    else:
        print(f"{len(records)} operation(s) on {model.n_components_} components; written to "
              f"{output_shown(args.output, outcome.result.n_frames)}"
              + (f"; expression weights to {args.weights}" if "weights" in summary else ""))
        particle_commands.print_edit_figures(summary)
    return 0


def add_apply(sub) -> None:
    p = sub.add_parser("apply", help="replay a project file and write its result")
    p.add_argument("project", metavar="PROJECT.json")
    p.add_argument("-o", "--output", required=True, metavar="OUT")
    p.add_argument("--force", action="store_true")
    p.add_argument("--json", action="store_true")
    usd_scene.add_components_option(p)
    p.set_defaults(run=run_apply)


def run_apply(args) -> int:
    from rtedit import pipeline
    from rtedit.edit.project import load_project
    from rtedit.io.safe_write import check_output
    project = load_project(args.project)
    inputs = tuple(project.inputs) + (args.project,)
    check_output(args.output, force=args.force, inputs=inputs)
    usd_scene.check_components_output(args)
    outcome = pipeline.run_project(project)
    print_warnings(outcome.warnings)
    if args.components:
        usd_export.write_components(outcome.result, outcome.model, outcome.edited.sources,
                                   outcome.edited.groups.components, args.output, force=args.force, inputs=inputs)
    else:
        usd_export.save_result(outcome.result, args.output, force=args.force, inputs=inputs)
    if args.json:
        print_json({"output": args.output, "operations": project.edits.to_list(), **outcome.figures()})
    else:
        print(f"project replayed ({len(project.edits.records)} edit(s)"
              f"{', transfer' if project.settings.transfer else ''}); written to "
              f"{output_shown(args.output, outcome.result.n_frames)}")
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


def _check_representations_k(data, k: int, option: str) -> None:
    """Every representation --representations compares must hold ``k`` components."""
    from rtedit.decompose.prepare import join
    for name in REPRESENTATIONS:
        numbers.check_k(k, join(list(data), representation=name).x, option, f"--representations: the {name} data")


def _representations(data, k: int, args) -> list:
    """The 4.2 comparison; a k that one representation cannot hold is one line naming the option."""
    from rtedit.analysis.metrics import representation_table
    try:
        return representation_table(data, k, args.seed)
    except (RteditError, ValueError):
        _check_representations_k(data, k, "--variance (which chose k)")
        raise


def run_analyze(args) -> int:
    from rtedit.analysis.metrics import component_table
    if args.plot:
        from rtedit.io.safe_write import check_output
        if Path(args.plot).suffix.lower() != ".png":
            raise UsageError(f"--plot {args.plot}: the plot is a PNG image: name it .png")
        check_output(args.plot, force=args.force, inputs=tuple(args.files))
    data = face_commands.load(args, args.files)
    if args.representations and args.variance is None:
        _check_representations_k(data, args.k, "-k")  # before the fit: it would be in vain
    model = _fit(args, data, settings_from_args(args), _names(args.files))
    out = {"components": component_table(model), **{k: v for k, v in _model_summary(model).items()
                                                     if k in ("frame_ranges", "clips", "n_components")}}
    regions = face_commands.regions_summary(model)
    if regions:
        out["regions"] = regions
    out.update(particle_commands.summary(model))
    if args.representations:
        out["representations"] = _representations(data, model.n_components_, args)
    if args.plot:
        from rtedit.analysis.plots import plot_analysis
        plot_analysis(model, out["components"], args.plot, force=args.force)
    if args.json:
        print_json(out)
        return 0
    rows = out["components"]
    if regions:
        print("regions: " + ", ".join(f"{r} ({len(m)} markers)" for r, m in regions.items()))
    keys = [k for k in rows[0] if k not in ("component", "style")]
    print("component " + " ".join(f"{k:>22}" for k in keys))
    for r in rows:
        mark = " *" if r.get("style") else "  "
        print(f"{r['component']:7d}{mark} " + " ".join(f"{r[k]:22.4f}" for k in keys))
    if any(r.get("style") for r in rows):
        print("* style components (auto); d_region uses them as the emotion subset E (Eq. 5)")
    particle_commands.print_features(out)
    if args.representations:
        print(f"\n{'representation':15} {'recon. error':>12} {'bone drift':>11} {'jerk':>10}  (share of height)")
        for r in out["representations"]:
            print(f"{r['representation']:15} {r['reconstruction_error']:12.4f} {r['bone_length_drift']:11.4f} "
                  f"{r['jerk']:10.2f}")
    if args.plot:
        print(f"plot written to {args.plot}")
    return 0


REGISTRY = [add_decompose, add_transfer, add_edit, add_apply, add_analyze]
