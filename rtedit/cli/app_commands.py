"""``rtedit demo`` and ``rtedit view``: the editor, or a rendered video where there is no display."""

from __future__ import annotations

import os
import sys

from rtedit.cli import batch_commands, numbers
from rtedit.cli.joint_maps import add_joint_map_option, joint_map_from_args
from rtedit.cli.render_command import add_face_mesh_options
from rtedit.cli.usage import UsageError
from rtedit.errors import RteditError


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def add_demo(sub) -> None:
    p = sub.add_parser("demo", help="open the editor on the built-in walk and sneak with the sneaky walk playing; "
                                    "demo face opens it on the built-in neutral and sad face takes, demo explosion on the built-in "
                                    "explosion with its height component scaled about the first frame (--out DIR "
                                    "writes them instead)")
    p.add_argument("what", nargs="?", choices=["face", "explosion", "library"], default=None,
                   help="face: the synthetic face takes (one sentence in five emotions) instead of the gaits; "
                        "explosion: the simulated explosion's particles (with --out: NPZ and a PLY sequence)")
    p.add_argument("--headless", metavar="OUT.mp4", nargs="?", const="rtedit-demo.mp4", default=None,
                   help="render the demo to a video instead of opening the editor (default rtedit-demo.mp4)")
    p.add_argument("--out", metavar="DIR", default=None,
                   help="write the built-in walk, run and sneak as BVH files into DIR and print their figures "
                        "(with face: the face takes as C3D, face.obj and markers.json)")
    p.add_argument("--seed", type=numbers.number("seed"), default=0)
    p.add_argument("--cycles", type=numbers.number("cycles"), default=3, help="gait cycles per clip, 1 to 100 (default 3)")
    p.add_argument("--particles", type=numbers.number("particles"), default=None,
                   help="with explosion: particles, 1 to 1,000,000 (default 50,000)")
    batch_commands.add_library_options(p)
    p.add_argument("--force", action="store_true", help="overwrite existing files")
    p.add_argument("--json", action="store_true")
    p.set_defaults(run=run_demo)


def demo_session(seed: int = 0, cycles: int = 3):
    """A session on the built-in walk and sneak, decomposed (k = 5), the style transferred."""
    from rtedit.app.session import Session
    from rtedit.edit.transfer import TransferSpec
    from rtedit.synth import generate
    session = Session()
    session.open_motions([generate("walk", cycles=cycles, seed=seed), generate("sneak", cycles=cycles, seed=seed)],
                         ["walk", "sneak"])
    session.wait()
    session.apply(session.state.with_settings(transfer=TransferSpec()), record_undo=False)
    session.set_baseline()
    session.wait()
    return session


def run_demo(args) -> int:
    if args.what == "library" or args.clips is not None:
        return batch_commands.run_demo_library(args)
    if args.particles is not None and args.what != "explosion":
        from rtedit.cli.usage import UsageError
        raise UsageError("--particles goes with 'rtedit demo explosion'")
    if args.what == "explosion":
        if args.out is not None:
            from rtedit.cli.commands import run_demo_explosion_files
            return run_demo_explosion_files(args)
        return _open_or_render(args, lambda: demo_explosion_session(args.seed, args.particles),
                               render_explosion_demo_video, "rtedit-demo-explosion.mp4", "explosion demo")
    if args.what == "face":
        if args.out is not None:
            from rtedit.cli.commands import run_demo_face_files
            return run_demo_face_files(args)
        return _open_or_render(args, lambda: demo_face_session(args.seed), render_face_demo_video,
                               "rtedit-demo-face.mp4", "face demo")
    if args.out is not None:
        from rtedit.cli.commands import run_demo_files
        return run_demo_files(args)
    if args.headless is None and has_display():
        from rtedit.app.runner import run
        run(demo_session(args.seed, args.cycles))
        return 0
    out = args.headless or "rtedit-demo.mp4"
    if args.headless is None:
        print(f"rtedit: no display: rendering the demo to {out} instead", file=sys.stderr)
    render_demo_video(demo_session(args.seed, args.cycles), out, force=args.force)
    return 0


def _open_or_render(args, session, render, default_video: str, what: str) -> int:
    """The editor on ``session()`` when there is a display and no ``--headless``, else ``render`` it to a video."""
    if args.headless is None and has_display():
        from rtedit.app.runner import run
        run(session())
        return 0
    out = args.headless or default_video
    _check_video(out, args.force)
    if args.headless is None:
        print(f"rtedit: no display: rendering the {what} to {out} instead", file=sys.stderr)
    render(session(), out, force=args.force)
    return 0


EXPLOSION_SCALE = 1.5  # the demo's scale of the plume's height component, about the first frame


def demo_explosion_session(seed: int = 0, particles: int | None = None):
    """A session on the built-in explosion, decomposed (k = 5), its height component scaled about the first frame."""
    from dataclasses import replace

    from rtedit.app.session import Session
    from rtedit.edit.settings import Decomposition, Settings
    from rtedit.synth.explosion import explosion
    session = Session()
    session.open_motions([explosion(50_000 if particles is None else particles, seed=seed)], ["explosion"],
                         Settings(decomposition=Decomposition(5, seed=seed)))
    session.wait(120.0)
    height = session.first_selection()
    if height is not None:
        weights = list(session.state.weights)
        weights[height] = EXPLOSION_SCALE
        session.apply(replace(session.state, weights=tuple(weights)), record_undo=False)
    session.set_baseline()
    session.wait(120.0)
    return session


def render_explosion_demo_video(session, path: str, *, force: bool = False) -> None:
    """The explosion demo (the original, and its height scaled about the first frame) side by side, headless."""
    from rtedit.render import encode
    from rtedit.render.context import headless_context
    from rtedit.render.views import motions_view
    kind = encode.output_format(path)
    _check_video(path, force)
    ctx = headless_context()
    size = encode.DEFAULT_SIZE[kind]
    items = [session.motions[0], session.results.processed]
    height = session.first_selection()
    if height is None or items[1] is None:
        raise RteditError("the explosion demo could not be decomposed in time: "
                          + (session.errors[-1] if session.errors else "the fit did not finish"))
    views = motions_view(ctx, items, size, labels=["original", f"component {height + 1} (height) x{EXPLOSION_SCALE:g} "
                                                               "about frame 0"], follow=False)
    _write_demo_video(ctx, views, size, kind, items[0].duration, path, force)
    session.close()


def demo_face_session(seed: int = 0):
    """A session on the built-in neutral and sad takes, joined and decomposed, sad's emotion transferred onto neutral."""
    from rtedit.app.session import Session
    from rtedit.edit.transfer import TransferSpec
    from rtedit.synth.face import face_take
    session = Session()
    session.open_motions([face_take(e, seed=seed).markers for e in ("neutral", "sad")], ["neutral", "sad"])
    session.wait()
    session.apply(session.state.with_settings(transfer=TransferSpec()), record_undo=False)
    session.set_baseline()
    session.wait()
    return session


def _check_video(path: str, force: bool) -> None:
    """Refuse, before any work, an output the headless demo cannot write."""
    from rtedit.io.safe_write import check_output
    from rtedit.render import encode
    if encode.output_format(path) == "png":
        raise RteditError(f"{path}: the headless demo writes a video (.mp4 or .gif)")
    check_output(path, force=force)


def render_face_demo_video(session, path: str, *, force: bool = False) -> None:
    """The face demo (neutral, sad, neutral with sad's emotion) as faces side by side, to a video, headless."""
    from rtedit.render import encode
    from rtedit.render.context import headless_context
    from rtedit.render.face_layer import FaceMarkerTrack, FaceModelTrack
    from rtedit.render.face_views import faces_side_by_side, on_rig, rig_for
    kind = encode.output_format(path)
    _check_video(path, force)
    ctx = headless_context()
    size = encode.DEFAULT_SIZE[kind]
    model = session.results.model
    rig = rig_for(model.data_.reference.names, model.data_.reference.n_points)
    tracks = [FaceModelTrack(ctx, model, rig, take=i) for i in range(2)]
    titles = ["A: neutral", "B: sad"]
    if session.results.processed is not None:
        tracks.append(FaceMarkerTrack(ctx, on_rig(session.results.processed, rig)[0], rig))
        titles.append("A with the emotion of B")
    views = faces_side_by_side(ctx, tracks, size, titles=titles)
    _write_demo_video(ctx, views, size, kind, (tracks[0].n_frames - 1) / tracks[0].fps, path, force)
    session.close()


def render_demo_video(session, path: str, *, force: bool = False) -> None:
    """The demo's three characters (walk, sneak, sneaky walk) to a video, headless."""
    from rtedit.io.safe_write import check_output
    from rtedit.render import encode
    from rtedit.render.context import headless_context
    from rtedit.render.views import motions_view
    kind = encode.output_format(path)
    if kind == "png":
        raise RteditError(f"{path}: the headless demo writes a video (.mp4 or .gif)")
    check_output(path, force=force)
    ctx = headless_context()
    size = encode.DEFAULT_SIZE[kind]
    items = session.motions[:2] + [session.results.processed]
    views = motions_view(ctx, items, size, labels=["A: walk", "B: sneak", "A with the style of B"])
    _write_demo_video(ctx, views, size, kind, items[0].duration, path, force)
    session.close()


def _write_demo_video(ctx, views, size, kind: str, duration: float, path: str, force: bool) -> None:
    """Draw ``duration`` seconds of the views at the format's frame rate into the video at ``path``."""
    from rtedit.render import encode
    from rtedit.render.compose import FrameRenderer
    fps = encode.DEFAULT_FPS[kind]
    count = encode.frame_count(duration, fps)
    fr = FrameRenderer(ctx, size, antialias="msaa")
    try:
        encode.write_video((fr.image(views, i / fps) for i in range(count)), count, path, fps, force=force)
    finally:
        fr.release()


def add_view(sub) -> None:
    p = sub.add_parser("view", help="open the editor on motion files (two files: A, the base, and B, the style) "
                                    "or on a project (.json)")
    p.add_argument("files", nargs="+", metavar="FILE")
    add_joint_map_option(p)
    add_face_mesh_options(p)
    p.set_defaults(run=run_view)


def run_view(args) -> int:
    if args.markers and not args.mesh:
        raise UsageError("--markers maps the markers onto the mesh --mesh gives: give --mesh too")
    if not has_display():
        raise RteditError("no display: the editor needs a window (use rtedit render to make images and video)")
    from rtedit.app.runner import run
    from rtedit.app.session import Session
    session = Session()
    session.face_mesh = (args.mesh, args.markers)
    if not session.open(args.files, joint_map_from_args(args)):
        raise RteditError(session.errors[-1])
    run(session)
    return 0


REGISTRY = [add_demo, add_view]
