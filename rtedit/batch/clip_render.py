"""One clip of ``rtedit batch render``: its preview, drawn with the worker's own headless context, and its
``batch info`` row for the contact sheet."""

from __future__ import annotations

from rtedit.batch.clip_info import clip_info, error_text

_context = None


def worker_context():
    """This process's headless OpenGL context (EGL, else OSMesa), made on first use and kept: each Dask
    worker process draws with its own."""
    global _context
    if _context is None:
        from rtedit.render.context import headless_context
        _context = headless_context()
    return _context


def draw_preview(motion, output: str, size: tuple, fps: float = 25.0) -> None:
    """A still of the clip's middle frame (``.png``), or the clip as a video (``.gif``, ``.mp4``), written
    atomically over any earlier preview."""
    from rtedit.render import encode
    from rtedit.render.compose import FrameRenderer
    from rtedit.render.views import motions_view
    ctx = worker_context()
    views = motions_view(ctx, [motion], size)
    fr = FrameRenderer(ctx, size)
    try:
        if encode.output_format(output) == "png":
            encode.write_png(fr.image(views, motion.duration / 2), output, force=True)
        else:
            count = encode.frame_count(motion.duration, fps)
            encode.write_video((fr.image(views, i / fps) for i in range(count)), count, output, fps, force=True)
    finally:
        fr.release()


def render_clip(path: str, output: str, size: tuple, joint_map: dict | None = None) -> dict:
    """The clip's preview at ``output`` and its figures (:data:`rtedit.batch.clip_info.COLUMNS`), with
    ``output_sha256``; a clip that cannot be read or drawn has its ``error`` and no preview."""
    from rtedit.io.input_hash import input_sha256
    from rtedit.errors import RteditError
    from rtedit.pipeline import load_inputs
    row = clip_info(path, joint_map)
    row["output"] = str(output)
    if row["error"]:
        return row
    try:
        draw_preview(load_inputs([path], joint_map)[0], output, size)
    except (RteditError, ValueError, OSError, MemoryError) as e:
        return row | {"error": error_text(path, e)}
    return row | {"output_sha256": input_sha256(output)}
