"""Writing rendered frames: PNG (Pillow), MP4 (H.264 yuv420p through imageio-ffmpeg), GIF.

Every file is written to a temporary name and renamed into place; a
progress bar goes to stderr when it is a terminal.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

from rtedit.errors import RteditError
from rtedit.io.safe_write import write_atomic

FORMATS = {".png": "png", ".mp4": "mp4", ".gif": "gif"}
DEFAULT_FPS = {"mp4": 30.0, "gif": 25.0}
DEFAULT_SIZE = {"png": (1280, 720), "mp4": (1280, 720), "gif": (640, 360)}


def output_format(path) -> str:
    ext = Path(path).suffix.lower()
    if ext not in FORMATS:
        raise RteditError(f"{path}: unknown output type {ext or '(none)'!r}; rtedit renders .png, .mp4 or .gif")
    return FORMATS[ext]


def write_png(image: np.ndarray, path, *, force: bool = False, inputs: tuple = ()) -> None:
    from PIL import Image
    write_atomic(path, lambda tmp: Image.fromarray(image).save(tmp, format="PNG"), force=force, inputs=inputs)


class Progress:
    """A one-line progress bar on stderr, shown only on a terminal.

    With ``RTEDIT_PROGRESS=lines`` in the environment it writes ``frame DONE/TOTAL``
    lines instead, for a program that runs rtedit and shows the progress itself
    (the editor's video export).
    """

    def __init__(self, total: int, what: str):
        self.total, self.what = total, what
        self.lines = os.environ.get("RTEDIT_PROGRESS") == "lines"
        self.on = sys.stderr.isatty() and not self.lines

    def step(self, done: int) -> None:
        if self.lines:
            sys.stderr.write(f"frame {done}/{self.total}\n")
            sys.stderr.flush()
        elif self.on:
            width = 30
            fill = int(width * done / max(self.total, 1))
            sys.stderr.write(f"\r{self.what} [{'#' * fill}{'.' * (width - fill)}] {done}/{self.total}")
            sys.stderr.flush()

    def close(self) -> None:
        if self.on:
            sys.stderr.write("\n")


def frame_count(duration: float, fps: float) -> int:
    """Frames of a video of ``duration`` seconds at ``fps``: one at 0 s, the last at or before the end.

    The 1e-9 of slack keeps a last frame that falls on the end despite
    rounding (``0.29 * 100`` is ``28.999999999999996``: 30 frames, not 29).
    """
    return int(np.floor(duration * fps + 1e-9)) + 1


def video_writer(path: str, kind: str, fps: float):
    """An imageio writer of RGB frames (height, width, 3): ``kind`` ``"mp4"`` (H.264, yuv420p) or ``"gif"``."""
    import imageio.v2 as imageio
    if kind == "mp4":
        return imageio.get_writer(path, format="FFMPEG", mode="I", fps=fps, codec="libx264", pixelformat="yuv420p",
                                  macro_block_size=1, quality=8, ffmpeg_log_level="error")
    return imageio.get_writer(path, format="GIF", mode="I", duration=1000.0 / fps, loop=0)


def write_video(frames, n_frames: int, path, fps: float, *, force: bool = False, inputs: tuple = ()) -> None:
    """Encode an iterable of RGB images (height, width, 3) as MP4 or GIF."""
    kind = output_format(path)
    progress = Progress(n_frames, f"encoding {Path(path).name}")

    def write(tmp: str):
        writer = video_writer(tmp, kind, fps)
        try:
            for i, img in enumerate(frames):
                writer.append_data(img)
                progress.step(i + 1)
        finally:
            writer.close()
            progress.close()
    write_atomic(path, write, force=force, inputs=inputs, suffix=Path(path).suffix)
