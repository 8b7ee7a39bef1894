"""Exporting the main view's characters as MP4 or GIF from the editor without blocking it.

Frames are rendered a few per GUI frame on the GL thread (GL calls must stay
there), encoded as they come by the same writer as ``rtedit render``, into a
:class:`~rtedit.io.safe_write.PendingFile` renamed into place when complete;
a failure or a cancel removes the temporary file and leaves any existing
output untouched.
"""

from __future__ import annotations

from rtedit.io.safe_write import PendingFile, check_output
from rtedit.render import encode
from rtedit.render.compose import FrameRenderer
from rtedit.render.views import motions_view

FRAMES_PER_STEP = 2


class VideoExport:
    """One running export; call :meth:`step` once per GUI frame until :attr:`done`.

    Parameters
    ----------
    ctx : moderngl.Context
    renderer : Renderer
        The editor's; the export's layers are released from it when it ends.
    items : list of Motion or PointMotion
        Drawn side by side.
    labels : list of str
        One per item.
    path : str
        An ``.mp4`` or ``.gif`` output.
    inputs : tuple of paths
        Files the output must not replace.
    force : bool
        Allow replacing an existing output.
    """

    def __init__(self, ctx, renderer, items: list, labels: list, path: str, *, inputs: tuple = (),
                 force: bool = False):
        kind = encode.output_format(path)
        if kind == "png":
            raise ValueError("a PNG is a single frame: use the PNG export")
        check_output(path, force=force, inputs=inputs)  # a bad name fails before anything is built
        self.size = encode.DEFAULT_SIZE[kind]
        self.fps = encode.DEFAULT_FPS[kind]
        self.views = motions_view(ctx, items, self.size, labels=labels)
        self.frames = FrameRenderer(ctx, self.size, renderer, antialias="msaa")
        self.total = encode.frame_count(max(m.duration for m in items), self.fps)
        self.done_frames = 0
        self.file = PendingFile(path, force=force, inputs=inputs)
        self.out = self.file.path
        try:
            self.writer = encode.video_writer(self.file.tmp, kind, self.fps)
        except BaseException:
            self.file.discard()
            self._release()
            raise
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
                self.file.commit()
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
            self.file.discard()
            self._finish()

    def _finish(self) -> None:
        self.done = True
        self._release()

    def _release(self) -> None:
        self.frames.release()
        for view in self.views:
            for tr in view.tracks:
                self.frames.renderer.forget(tr.layer)
                tr.layer.recon.release()
