"""The subcommands. Each ``add_*`` registers a parser whose ``run`` does the work;
heavy modules are imported inside ``run`` so start-up stays light."""

from __future__ import annotations

import json
import sys


def _print_json(obj) -> None:
    json.dump(obj, sys.stdout, indent=2, default=float)
    sys.stdout.write("\n")


def add_info(sub) -> None:
    p = sub.add_parser("info", help="print what a motion file holds and flag problems")
    p.add_argument("files", nargs="+", metavar="FILE")
    p.add_argument("--json", action="store_true", help="print one JSON object per file (a list)")
    p.set_defaults(run=run_info)


def run_info(args) -> int:
    from rtedit.io import load
    from rtedit.io.describe import describe, format_description
    infos = [describe(path, load(path)) for path in args.files]
    if args.json:
        _print_json(infos if len(infos) > 1 else infos[0])
    else:
        print("\n".join(format_description(i) for i in infos))
    return 0


def add_demo(sub) -> None:
    p = sub.add_parser("demo", help="generate the built-in walk, run and sneak and write them as BVH")
    p.add_argument("--out", default="rtedit-demo", metavar="DIR",
                   help="folder for walk.bvh, run.bvh, sneak.bvh (default: ./rtedit-demo)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--cycles", type=int, default=3, help="gait cycles per clip (default 3)")
    p.add_argument("--force", action="store_true", help="overwrite existing files")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=run_demo)


def run_demo(args) -> int:
    from pathlib import Path

    from rtedit.errors import RteditError
    from rtedit.io.bvh_writer import write_bvh
    from rtedit.synth import generate
    from rtedit.synth.figures import gait_figures
    if args.cycles < 1:
        raise RteditError("--cycles must be at least 1")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for style in ("walk", "run", "sneak"):
        motion = generate(style, cycles=args.cycles, seed=args.seed)
        path = out / f"{style}.bvh"
        write_bvh(motion, path, force=args.force)
        rows.append({"style": style, "path": str(path), **gait_figures(motion)})
    if args.json:
        _print_json(rows)
        return 0
    print(f"{'style':6} {'frames':>6} {'fps':>4} {'speed m/s':>9} {'cadence':>7} "
          f"{'lean deg':>8} {'knee deg':>8} {'flight %':>8}  file")
    for r in rows:
        print(f"{r['style']:6} {r['frames']:6d} {r['fps']:4.0f} {r['speed_m_per_s']:9.2f} "
              f"{r['cadence_steps_per_min']:7.0f} {r['trunk_lean_deg']:8.1f} {r['knee_flexion_deg']:8.1f} "
              f"{100 * r['flight_share']:8.1f}  {r['path']}")
    return 0


def _method_commands():
    from rtedit.cli import method_commands, render_command
    return method_commands.REGISTRY + render_command.REGISTRY


REGISTRY = [add_info, add_demo, *_method_commands()]
