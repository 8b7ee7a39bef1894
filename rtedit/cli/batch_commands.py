"""``rtedit batch info|transfer|render``: a whole library of clips at once, on Dask; ``rtedit demo library``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rtedit.cli import numbers
from rtedit.cli.joint_maps import add_joint_map_option, joint_map_from_args
from rtedit.cli.output import print_json
from rtedit.cli.usage import UsageError
from rtedit.errors import RteditError

COUNTS = {"--workers": numbers.Range(int, 1, 1024, ("--workers",), why="local worker processes"),
          "--clips": numbers.Range(int, 1, 100_000, ("--clips",), why="clips of the synthetic library")}
"""The whole-number options of this module (not in :data:`rtedit.cli.numbers.RANGES`, whose table the
README prints; ``--workers`` and ``--clips`` are for the lead to move there)."""


def _count(option: str):
    r = COUNTS[option]

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = None
        if value is None or not r.contains(value):
            raise argparse.ArgumentTypeError(f"{option} must be {r.describe()}, got {text!r}")
        return value
    return parse


def _common(p, output_help: str) -> None:
    p.add_argument("inputs", nargs="+", metavar="INPUT", help="motion files, folders (searched recursively) or "
                                                              "glob patterns")
    p.add_argument("-o", "--output", required=True, metavar=output_help)
    p.add_argument("--include", action="append", default=[], metavar="PATTERN",
                   help="only clips whose name or path in the library matches (repeatable), e.g. '*walk*'")
    p.add_argument("--exclude", action="append", default=[], metavar="PATTERN",
                   help="leave out clips whose name or path matches (repeatable)")
    p.add_argument("--workers", type=_count("--workers"), default=None, metavar="N",
                   help="local worker processes (default one per core)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", default=None,
                   help="run on this Dask cluster instead of a local one (dask scheduler / dask worker, "
                        "dask-jobqueue, Kubernetes)")
    p.add_argument("--force", action="store_true", help="overwrite, and redo clips already done")
    p.add_argument("--json", action="store_true", help="print the run's figures as JSON")


def add_batch(sub) -> None:
    p = sub.add_parser("batch", help="a whole library at once on Dask: index it, give it a style, render previews")
    modes = p.add_subparsers(dest="mode", metavar="MODE", required=True, parser_class=type(p))
    info = modes.add_parser("info", help="one table row per clip (CSV or JSON Lines): figures, or the error")
    _common(info, "TABLE.csv|TABLE.jsonl")
    add_joint_map_option(info)
    info.set_defaults(run=run_batch_info)

    tr = modes.add_parser("transfer", help="give every clip the style of STYLE, as rtedit transfer does")
    _common(tr, "OUTDIR")
    tr.add_argument("--style", required=True, metavar="STYLE.bvh")
    tr.add_argument("--style-neutral", metavar="NEUTRAL.bvh", default=None,
                    help="learn the style once from NEUTRAL and STYLE and project each clip into it")
    tr.add_argument("--component", type=numbers.components, default="auto", metavar="N[,N...]|auto")
    tr.add_argument("--align-dof", default="left_thigh", metavar="left_thigh|right_thigh|JOINT:CHANNEL")
    tr.add_argument("--amount", type=numbers.number("amount"), default=1.0, metavar="LAMBDA",
                    help="interpolation from base (0) to stylised (1), -10 to 10; default 1")
    tr.add_argument("--band", type=numbers.number("band"), default=None, metavar="N", help="DTW window in frames")
    from rtedit.cli.method_commands import _add_decomposition_options, _post_options
    _add_decomposition_options(tr, default_k=5)
    _post_options(tr)
    tr.set_defaults(run=run_batch_transfer)

    render = modes.add_parser("render", help="a preview per clip and an index.html contact sheet")
    _common(render, "OUTDIR")
    render.add_argument("--size", type=numbers.size, default=(320, 180), metavar="WxH",
                        help="preview size (default 320x180)")
    render.add_argument("--format", choices=["png", "gif", "mp4"], default="png",
                        help="png: the middle frame (default); gif or mp4: the whole clip")
    add_joint_map_option(render)
    render.set_defaults(run=run_batch_render)


def _clips(args):
    from rtedit.batch.clips import find_clips
    return find_clips(args.inputs, args.include, args.exclude)


def _client(args):
    from rtedit.batch.engine import dask_client
    if args.scheduler and args.workers:
        raise UsageError("--workers is for a local cluster; an existing one (--scheduler) has its own workers")
    return dask_client(args.workers, args.scheduler)


def _outdir(args) -> Path:
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise RteditError(f"{args.output}: is a file; the output is a folder")
    return out


def _report(figures: dict, args, what: str, errors) -> int:
    if args.json:
        print_json(figures)
    else:
        print(what)
    for error in errors:
        print(f"rtedit: error: {error}", file=sys.stderr)
    return 1 if figures["failed"] else 0


def run_batch_info(args) -> int:
    import time

    from rtedit.batch.library_info import index_library
    from rtedit.batch.tables import table_kind
    from rtedit.io.safe_write import check_output
    table_kind(args.output)
    clips = _clips(args)
    check_output(args.output, force=args.force, inputs=tuple(c.path for c in clips))  # before the cluster starts
    start = time.perf_counter()
    with _client(args) as client:
        figures = index_library(client, clips, args.output, joint_map=joint_map_from_args(args), force=args.force)
    figures.update(table=args.output, seconds=round(time.perf_counter() - start, 3))
    return _report(figures, args, f"{figures['clips']} clips ({figures['frames']} frames), {figures['failed']} "
                                  f"unreadable; table written to {args.output}", ())


def run_batch_transfer(args) -> int:
    from rtedit.batch.clip_transfer import StyleSource
    from rtedit.batch.library_transfer import outputs_for, style_library
    from rtedit.cli.method_commands import settings_from_args
    from rtedit.edit.transfer import TransferSpec
    spec = TransferSpec(components=args.component, align_dof=args.align_dof, amount=args.amount, band=args.band,
                        neutral=bool(args.style_neutral))
    settings = settings_from_args(args, transfer=spec)
    clips, outdir, source = _clips(args), _outdir(args), StyleSource(args.style, args.style_neutral)
    outputs = outputs_for(clips, outdir, source, args.force)
    outdir.mkdir(parents=True, exist_ok=True)
    with _client(args) as client:
        figures = style_library(client, clips, outputs, outdir, source, settings, force=args.force)
    return _report(figures, args, f"{len(clips)} clips: {figures['done']} given the style, {figures['failed']} "
                                  f"failed, {figures['skipped']} unchanged; summary in {figures['summary']}",
                   figures["errors"])


def run_batch_render(args) -> int:
    from rtedit.batch.library_render import outputs_for, preview_library
    if args.format == "mp4" and (args.size[0] % 2 or args.size[1] % 2):
        raise RteditError(f"--size {args.size[0]}x{args.size[1]}: MP4 (H.264, yuv420p) needs even width and height")
    clips, outdir = _clips(args), _outdir(args)
    outputs = outputs_for(clips, outdir, args.format, args.force)
    outdir.mkdir(parents=True, exist_ok=True)
    with _client(args) as client:
        figures = preview_library(client, clips, outputs, outdir, args.size, args.format,
                                  joint_map=joint_map_from_args(args), force=args.force)
    return _report(figures, args, f"{len(clips)} clips: {figures['done']} previews drawn, {figures['failed']} "
                                  f"failed, {figures['skipped']} unchanged; contact sheet {figures['index']}",
                   figures["errors"])


def add_library_options(p) -> None:
    """``--clips`` of ``rtedit demo library``."""
    p.add_argument("--clips", type=_count("--clips"), default=None,
                   help="with library: the synthetic library's clips, 1 to 100,000 (default 20)")


def run_demo_library(args) -> int:
    """``rtedit demo library --out DIR [--clips N]``: N built-in gaits of varied cadence, stride, posture and
    arm swing as BVH files under DIR/walk, DIR/run and DIR/sneak."""
    from collections import Counter

    from rtedit.synth.library import library, write_library
    if args.what != "library":
        raise UsageError("--clips goes with 'rtedit demo library'")
    if args.out is None:
        raise RteditError("rtedit demo library needs --out DIR (it writes the clips there)")
    if args.headless is not None:
        raise UsageError("rtedit demo library writes files (--out DIR); --headless is for the editor's demos")
    n = args.clips or 20
    paths = write_library(args.out, n, seed=args.seed, cycles=args.cycles, force=args.force)
    kinds = Counter(c.kind for c in library(n, args.seed))
    if args.json:
        print_json({"clips": n, "seed": args.seed, "kinds": dict(kinds), "paths": [str(p) for p in paths]})
    else:
        print(f"{n} clips ({', '.join(f'{kinds[k]} {k}' for k in sorted(kinds))}; seed {args.seed}) written under "
              f"{args.out}")
    return 0


REGISTRY = [add_batch]
