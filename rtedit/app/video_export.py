"""Exporting the main view's characters as MP4 or GIF from the editor without blocking it.

Frames are rendered a few per GUI frame on the GL thread (GL calls must stay
there), encoded as they come, written to a temporary file in the output's
folder and renamed into place when complete; a failure or a cancel removes
the temporary file and leaves any existing output untouched.
"""

from __future__ import annotations

import os
import tempfile

import numpy as np

from rtedit.io.safe_write import check_output
from rtedit.render import encode
from rtedit.render.compose import FrameRenderer
from rtedit.render.views import motions_view

FRAMES_PER_STEP = 2


class VideoExport:
    """One running export; call :meth:`step` once per GUI frame until :attr:`done`."""

    def __init__(self, ctx, renderer, items: list, labels: list, path: str, *, inputs: tuple = (),
                 force: bool = False):
        import imageio.v2 as imageio
        kind = encode.output_format(path)
        if kind == "png":
            raise ValueError("a PNG is a single frame: use the PNG export")
        self.out = check_output(path, force=force, inputs=inputs)
        self.size = encode.DEFAULT_SIZE[kind]
        self.fps = encode.DEFAULT_FPS[kind]
        self.views = motions_view(ctx, items, self.size, labels=labels)
        self.frames = FrameRenderer(ctx, self.size, renderer, antialias="msaa")
        duration = max(m.duration for m in items)
        self.total = int(np.floor(duration * self.fps + 1e-9)) + 1
        self.done_frames = 0
        fd, self.tmp = tempfile.mkstemp(prefix=f".{self.out.name}.", suffix=self.out.suffix, dir=self.out.parent)
        os.close(fd)
        if kind == "mp4":
            self.writer = imageio.get_writer(self.tmp, format="FFMPEG", mode="I", fps=self.fps, codec="libx264",
                                             pixelformat="yuv420p", macro_block_size=1, quality=8,
                                             ffmpeg_log_level="error")
        else:
            self.writer = imageio.get_writer(self.tmp, format="GIF", mode="I", duration=1000.0 / self.fps, loop=0)
        self.done = False
        self.error = None

    @property
    def progress(self) -> float:
        return self.done_frames / max(self.total, 1)

    def step(self) -> None:
        """Render and encode the next few frames; finish (rename into place) after the last."""
        if self.done:
            return
        try:
            for _ in range(FRAMES_PER_STEP):
                if self.done_frames >= self.total:
                    break
                self.writer.append_data(self.frames.image(self.views, self.done_frames / self.fps))
                self.done_frames += 1
            if self.done_frames >= self.total:
                self.writer.close()
                umask = os.umask(0)
                os.umask(umask)
                os.chmod(self.tmp, 0o666 & ~umask)
                os.replace(self.tmp, self.out)
                self._finish()
        except Exception as e:  # disk full, encoder failure: report, keep the editor
            self.error = f"{self.out}: export failed ({e})"
            self.cancel()

    def cancel(self) -> None:
        if not self.done:
            try:
                self.writer.close()
            except Exception:
                pass
            if os.path.exists(self.tmp):
                os.unlink(self.tmp)
            self._finish()

    def _finish(self) -> None:
        self.done = True
        self.frames.release()
        for view in self.views:
            for tr in view.tracks:
                self.frames.renderer.forget(tr.layer)
                tr.layer.recon.release()
