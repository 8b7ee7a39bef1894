"""The subcommands. Each ``add_*`` registers a parser whose ``run`` does the work;
heavy modules are imported inside ``run`` so start-up stays light."""

from __future__ import annotations

import sys

from rtedit.cli.joint_maps import add_joint_map_option, joint_map_from_args
from rtedit.cli.output import print_json


def add_info(sub) -> None:
    p = sub.add_parser("info", help="print what a motion file holds and flag problems")
    p.add_argument("files", nargs="+", metavar="FILE")
    p.add_argument("--json", action="store_true", help="print one JSON object per file (a list)")
    add_joint_map_option(p)
    p.set_defaults(run=run_info)


def run_info(args) -> int:
    from rtedit.io.describe import describe, format_description
    from rtedit.pipeline import load_inputs
    from rtedit.errors import RteditError
    joint_map = joint_map_from_args(args)
    infos, failed = [], 0
    for path in args.files:  # every readable file is described; each unreadable one is one line
        try:
            info = describe(path, load_inputs([path], joint_map)[0])
        except RteditError as e:
            if len(args.files) == 1:
                raise
            failed += 1
            info = {"path": path, "error": str(e)}
            print(f"rtedit: error: {e}", file=sys.stderr)
        infos.append(info)
        if not args.json and "error" not in info:
            print(format_description(info), flush=True)
    if args.json:
        print_json(infos if len(infos) > 1 else infos[0])
    return 1 if failed else 0


def run_demo_files(args) -> int:
    """``rtedit demo --out DIR``: the built-in clips as BVH files, with their figures."""
    from pathlib import Path

    from rtedit.io.bvh_writer import write_bvh
    from rtedit.synth import generate
    from rtedit.synth.figures import gait_figures
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for style in ("walk", "run", "sneak"):
        motion = generate(style, cycles=args.cycles, seed=args.seed)
        path = out / f"{style}.bvh"
        write_bvh(motion, path, force=args.force)
        rows.append({"style": style, "path": str(path), **gait_figures(motion)})
    if args.json:
        print_json(rows)
        return 0
    print(f"{'style':6} {'frames':>6} {'fps':>4} {'speed m/s':>9} {'cadence':>7} "
          f"{'lean deg':>8} {'knee deg':>8} {'flight %':>8}  file")
    for r in rows:
        print(f"{r['style']:6} {r['frames']:6d} {r['fps']:4.0f} {r['speed_m_per_s']:9.2f} "
              f"{r['cadence_steps_per_min']:7.0f} {r['trunk_lean_deg']:8.1f} {r['knee_flexion_deg']:8.1f} "
              f"{100 * r['flight_share']:8.1f}  {r['path']}")
    return 0


def run_demo_face_files(args) -> int:
    """``rtedit demo face --out DIR``: the built-in face takes as C3D, the face as OBJ, the marker map as JSON."""
    from pathlib import Path

    from rtedit.face import default_layout, load_default_face
    from rtedit.io import save
    from rtedit.io.obj import write_obj
    from rtedit.io.safe_write import check_output, write_text
    from rtedit.synth.face import EMOTIONS, SENTENCE, face_take
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    paths = {e: out / f"{e}.c3d" for e in EMOTIONS}
    obj, markers = out / "face.obj", out / "markers.json"
    for path in (*paths.values(), obj, markers):
        check_output(path, force=args.force)
    face, layout = load_default_face(), default_layout()
    write_obj(obj, face.vertices, face.quads, force=args.force,
              comment=f"rtedit's built-in face: the ICT-FaceKit generic face (USC Institute for Creative "
                      f"Technologies, MIT licence); {face.n_vertices} vertices in cm, Y up, facing +Z; "
                      f"markers.json names the vertex of each marker")
    write_text(markers, layout.to_json_text(), force=args.force)
    rows = []
    for emotion, path in paths.items():
        take = face_take(emotion, seed=args.seed)
        save(take.markers, path, force=args.force)
        rows.append({"emotion": emotion, "path": str(path), "frames": take.n_frames, "fps": take.fps,
                     "markers": take.markers.n_points, "units": take.markers.units,
                     "duration_s": round(take.markers.duration, 3), "syllables": len(take.syllables),
                     "blinks": len(take.blinks)})
    if args.json:
        print_json({"sentence": SENTENCE, "takes": rows, "mesh": str(obj), "marker_map": str(markers)})
        return 0
    print(f"sentence: {SENTENCE}")
    print(f"{'emotion':9} {'frames':>6} {'fps':>4} {'markers':>7} {'syllables':>9} {'blinks':>6}  file")
    for r in rows:
        print(f"{r['emotion']:9} {r['frames']:6d} {r['fps']:4.0f} {r['markers']:7d} {r['syllables']:9d} "
              f"{r['blinks']:6d}  {r['path']}")
    print(f"mesh {obj} ({face.n_vertices} vertices, cm), marker map {markers}")
    return 0


def run_demo_explosion_files(args) -> int:
    """``rtedit demo explosion --out DIR``: the built-in explosion as ``explosion.npz`` and the PLY sequence
    ``explosion.####.ply``, with its figures."""
    from pathlib import Path

    from rtedit.io import save
    from rtedit.io.ply_files import frame_paths
    from rtedit.io.safe_write import check_output
    from rtedit.synth.explosion import explosion, plume_shape
    frames, fps = 120, 33.0
    n = 50_000 if args.particles is None else args.particles
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    npz, ply = out / "explosion.npz", out / "explosion.####.ply"
    check_output(npz, force=args.force)
    for path in frame_paths(ply, frames):
        check_output(path, force=args.force)
    cloud = explosion(n, frames=frames, fps=fps, seed=args.seed)
    save(cloud, npz, force=args.force)
    save(cloud, ply, force=args.force)
    mid, last = plume_shape(cloud, frames // 2), plume_shape(cloud, frames - 1)
    info = {"particles": cloud.n_points, "frames": cloud.n_frames, "fps": cloud.fps,
            "duration_s": round(cloud.duration, 3), "units": cloud.units, "seed": args.seed,
            "attributes": list(cloud.attributes), "born_by_frame": int(cloud.lifetimes()[0].max()),
            "top_m": round(last["top"], 2), "drift_m": round(last["centroid"][0] - cloud.positions[0, :, 0].mean(), 2),
            "cap_stem_ratio_mid": round(mid["ratio"], 2), "cap_radius_mid_m": round(mid["cap_radius"], 2),
            "stem_radius_mid_m": round(mid["stem_radius"], 2), "npz": str(npz), "ply": str(ply)}
    if args.json:
        print_json(info)
        return 0
    print(f"explosion: {info['particles']} particles, {info['frames']} frames at {fps:g} fps "
          f"({info['duration_s']:.2f} s), m, attributes {', '.join(info['attributes'])}; "
          f"all born by frame {info['born_by_frame']}")
    print(f"  mid-sequence (frame {frames // 2}): cap radius {info['cap_radius_mid_m']:.2f} m, stem "
          f"{info['stem_radius_mid_m']:.2f} m (ratio {info['cap_stem_ratio_mid']:.1f}); last frame: top "
          f"{info['top_m']:.1f} m, drift {info['drift_m']:.1f} m downwind")
    print(f"  {npz}")
    print(f"  {ply} ({frames} files)")
    return 0


def _other_commands():
    from rtedit.cli import app_commands, batch_commands, method_commands, render_command
    return app_commands.REGISTRY + method_commands.REGISTRY + render_command.REGISTRY + batch_commands.REGISTRY


REGISTRY = [add_info, *_other_commands()]
