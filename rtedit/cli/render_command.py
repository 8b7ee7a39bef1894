"""``rtedit render``: motions, models and projects to PNG, MP4 or GIF, with no display."""

from __future__ import annotations

import argparse
from pathlib import Path

from rtedit.cli import numbers
from rtedit.cli.joint_maps import add_joint_map_option, joint_map_from_args
from rtedit.cli.output import print_warnings
from rtedit.errors import RteditError


def _camera(text: str) -> dict:
    """``three-quarter`` / ``front`` / ``side`` / ``back`` / ``top``, optionally ``,yaw=..,pitch=..,zoom=..``."""
    from rtedit.render.camera import PRESETS
    out: dict = {}
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        if "=" in part:
            key, _, value = part.partition("=")
            if key not in ("yaw", "pitch", "zoom"):
                raise argparse.ArgumentTypeError(f"camera setting {key!r} is not one of yaw, pitch, zoom")
            out[key] = numbers.read(key, value, key)
        elif part in PRESETS:
            out["preset"] = part
        else:
            raise argparse.ArgumentTypeError(f"unknown camera {part!r}; presets: {', '.join(PRESETS)}")
    return out


def add_face_mesh_options(p):
    """``--mesh`` and ``--markers``: the face mesh marker files drive (render and view)."""
    face = p.add_argument_group("faces (marker files and marker models)")
    face.add_argument("--mesh", metavar="MESH.obj", default=None,
                      help="the face mesh the markers drive (default: the built-in face when the markers are "
                           "rtedit's layout or OpenFace's 68 landmarks; for MediaPipe's 468 landmarks give its "
                           "canonical face here)")
    face.add_argument("--markers", metavar="MAP.json", default=None,
                      help="with --mesh: marker name -> vertex index (default: the markers' first frame snapped "
                           "onto the mesh)")
    return face


def add_render(sub) -> None:
    p = sub.add_parser("render", help="render motions, models or projects to PNG, MP4 or GIF (no display needed)")
    p.add_argument("inputs", nargs="+", metavar="INPUT", help="motion files (side by side), a model .npz or a project .json")
    p.add_argument("-o", "--output", required=True, metavar="OUT.png|OUT.mp4|OUT.gif")
    p.add_argument("--frame", type=numbers.number("frame"), default=None, metavar="N",
                   help="frame for a PNG (default the middle)")
    p.add_argument("--size", type=numbers.size, default=None, metavar="WxH",
                   help="image size (default 1280x720; GIF 640x360)")
    p.add_argument("--fps", type=numbers.number("fps"), default=None, metavar="F",
                   help="video frame rate, 1 to 240 (default 30 for MP4, 25 for GIF)")
    p.add_argument("--components", action="store_true",
                   help="the grid of component motions with the reconstruction last (the paper's Fig. 4)")
    p.add_argument("-k", type=numbers.number("k"), default=5,
                   help="components when decomposing for --components (default 5)")
    p.add_argument("--seed", type=numbers.number("seed"), default=0)
    p.add_argument("--camera", type=_camera, default={}, metavar="PRESET[,yaw=D,pitch=D,zoom=F]",
                   help="three-quarter (default), front, side, back, top; angles in degrees "
                        "(yaw -360 to 360, pitch -89 to 89), zoom 0.01 to 100")
    p.add_argument("--up", choices=["y", "z"], default="y", help="the data's up axis (default y)")
    p.add_argument("--no-ground", action="store_true")
    p.add_argument("--fixed-camera", action="store_true", help="do not follow the character")
    p.add_argument("--overlay", action="store_true", help="draw several motions on top of each other")
    p.add_argument("--frame-overlay", action="store_true",
                   help="draw the frame number and time in the bottom-left corner")
    p.add_argument("--trails", action="store_true",
                   help="particles: the trajectories of some of them and the path of the plume's top, over the "
                        "sprites (give the original and the edited explosion to see them side by side)")
    p.add_argument("--antialias", choices=["msaa", "fxaa", "none"], default="msaa",
                   help="edge smoothing: 4x MSAA (default), FXAA or none")
    face = add_face_mesh_options(p)
    face.add_argument("--markers-only", action="store_true", help="draw marker files as points, not as a face")
    face.add_argument("--show-markers", action="store_true", help="draw the markers on the face")
    face.add_argument("--heat", action="store_true",
                      help="with a face's component grid: paint each component's influence on its face")
    add_joint_map_option(p)
    p.add_argument("--force", action="store_true")
    p.set_defaults(run=run_render)


def _load(paths, k: int, seed: int, want_model: bool, joint_map: dict | None = None):
    """(items to draw, labels, model or None) for the inputs."""
    from rtedit import pipeline
    from rtedit.decompose.model_file import MODEL_FORMAT, load_model
    from rtedit.edit.settings import Decomposition, Settings
    if len(paths) == 1 and paths[0].lower().endswith(".json"):
        from rtedit.edit.project import load_project
        outcome = pipeline.run_project(load_project(paths[0]))
        print_warnings(outcome.warnings)
        return [outcome.result], [Path(paths[0]).stem], outcome.model
    if len(paths) == 1 and paths[0].lower().endswith(".npz"):
        from rtedit.io.npz_motion import npz_format
        if npz_format(paths[0]) == MODEL_FORMAT:
            return [], [], load_model(paths[0])
    items = pipeline.load_inputs(paths, joint_map)
    labels = [Path(p).stem for p in paths] if len(paths) > 1 else [""]
    model = None
    if want_model:
        fitted = numbers.fit(items, Settings(decomposition=Decomposition(k, seed=seed),
                                             joint_map=tuple(sorted((joint_map or {}).items()))), tuple(labels))
        print_warnings(fitted.warnings)
        model = fitted.model
    return items, labels, model


def _face_rig(args, items, model):
    """The face rig the inputs are drawn on, or ``None`` for points (and anything that is not markers)."""
    from rtedit.motion.point_motion import PointMotion
    from rtedit.render.face_views import rig_for
    if args.markers_only:
        if args.mesh or args.markers or args.show_markers or args.heat:
            raise RteditError("--markers-only draws points: it takes no --mesh, --markers, --show-markers or --heat")
        return None
    markers = [d for d in items if isinstance(d, PointMotion) and d.kind == "markers"]
    if model is not None and model.data_.representation == "markers" and not markers:
        ref = model.data_.reference
        markers = [ref]
    if not markers or len(markers) != len(items or markers):
        if args.mesh or args.markers:
            raise RteditError("--mesh and --markers are for marker files and marker models (faces)")
        return None
    first = markers[0]
    rig = rig_for(first.names, first.n_points, mesh=args.mesh, marker_map=args.markers,
                  rest=first.positions[0] if args.mesh and not args.markers else None)
    if rig is None and (args.show_markers or args.heat):
        raise RteditError("--show-markers and --heat draw on a face: these markers are not one rtedit knows "
                          "(give --mesh and --markers)")
    return rig


def _face_views(ctx, args, items, labels, model, rig, size):
    """Marker files as faces side by side, or a marker model's component grid as faces."""
    from rtedit.render.face_views import face_grid, marker_face_view, on_rig
    if args.components or not items:
        if model is None:
            raise RteditError("the component grid needs a model")
        return face_grid(ctx, model, size, rig=rig, camera=args.camera, heat=args.heat)
    if args.heat:
        raise RteditError("--heat paints components: add --components (or render a model file)")
    drawn, notes = [], []
    for d, label in zip(items, labels):
        points, moved = on_rig(d, rig)
        drawn.append(points)
        if moved:
            notes.append(f"{label or 'the markers'}: not on the mesh's face, scale or pose; retargeted onto it "
                         "with the first frame as the neutral face")
    print_warnings(notes)
    return marker_face_view(ctx, drawn, rig, size, labels=labels if len(items) > 1 else None, camera=args.camera,
                            markers=args.show_markers, up=args.up)


def run_render(args) -> int:
    from rtedit.io.safe_write import check_output
    from rtedit.render import encode
    kind = encode.output_format(args.output)
    size = args.size or encode.DEFAULT_SIZE[kind]
    if kind == "mp4" and (size[0] % 2 or size[1] % 2):
        raise RteditError(f"--size {size[0]}x{size[1]}: MP4 (H.264, yuv420p) needs even width and height")
    check_output(args.output, force=args.force, inputs=tuple(args.inputs))
    items, labels, model = _load(args.inputs, args.k, args.seed, args.components, joint_map_from_args(args))
    from rtedit.decompose.particles import is_particles
    from rtedit.render.compose import FrameRenderer
    from rtedit.render.context import headless_context
    from rtedit.render.views import component_grid, motions_view
    rig = _face_rig(args, items, model)
    if args.trails and (args.components or not items or not all(is_particles(d) for d in items)):
        raise RteditError("--trails draws particle files' trajectories: give particle files (NPZ or PLY "
                          "sequences), without --components")
    ctx = headless_context()
    ground = not args.no_ground
    if rig is not None:
        views = _face_views(ctx, args, items, labels, model, rig, size)
    elif args.components or not items:
        if model is None or model.data_.representation not in ("points", "markers"):
            raise RteditError("the component grid draws point-based models (representation points or markers)")
        views = component_grid(ctx, model, size, camera=args.camera, up=args.up, ground=ground)
    else:
        views = motions_view(ctx, items, size, labels=labels, camera=args.camera, up=args.up, ground=ground,
                             follow=not args.fixed_camera, overlay=args.overlay, trails=args.trails)
    for v in views:
        v.follow = v.follow and not args.fixed_camera
    frames = views[0].tracks[0]
    duration = max((tr.n_frames - 1) / tr.fps for v in views for tr in v.tracks)
    fr = FrameRenderer(ctx, size, antialias=args.antialias)
    try:
        if kind == "png":
            n = frames.n_frames
            frame = n // 2 if args.frame is None else args.frame
            if not 0 <= frame < n:
                raise RteditError(f"--frame {frame} is past the end: the clip has {n} frames (0 to {n - 1})")
            encode.write_png(fr.image(views, frame / frames.fps, frame_overlay=args.frame_overlay), args.output,
                             force=args.force, inputs=tuple(args.inputs))
        else:
            if args.frame is not None:
                raise RteditError("--frame is for PNG output; a video renders the whole clip")
            fps = encode.DEFAULT_FPS[kind] if args.fps is None else args.fps
            count = encode.frame_count(duration, fps)
            encode.write_video((fr.image(views, i / fps, frame_overlay=args.frame_overlay) for i in range(count)),
                               count, args.output, fps, force=args.force, inputs=tuple(args.inputs))
    finally:
        fr.release()
    return 0


REGISTRY = [add_render]
