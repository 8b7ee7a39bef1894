"""The terminal's progress bar of a batch: clips done, failed and remaining."""

from __future__ import annotations

import sys
import time


class ProgressBar:
    """One line redrawn in place on a terminal; silent when the stream is not one.

    Parameters
    ----------
    total : int
        Clips to do in this run.
    skipped : int
        Clips already done and unchanged (shown, not counted as work).
    stream : file, optional
        Default ``sys.stderr``.
    """

    WIDTH = 30

    def __init__(self, total: int, skipped: int = 0, stream=None):
        self.total, self.skipped = total, skipped
        self.done = self.failed = 0
        self.stream = stream or sys.stderr
        self.live = bool(getattr(self.stream, "isatty", lambda: False)())
        self._shown = 0.0

    def step(self, failed: bool) -> None:
        """One clip finished (``failed`` when it is recorded as failed)."""
        self.done += not failed
        self.failed += failed
        now = time.monotonic()
        if self.live and (now - self._shown > 0.1 or self.done + self.failed == self.total):
            self._shown = now
            self.stream.write("\r" + self.line())
            self.stream.flush()

    def line(self) -> str:
        finished = self.done + self.failed
        filled = self.WIDTH * finished // max(self.total, 1)
        skipped = f", {self.skipped} unchanged" if self.skipped else ""
        return (f"[{'#' * filled}{'.' * (self.WIDTH - filled)}] {self.done} done, {self.failed} failed, "
                f"{self.total - finished} remaining{skipped}")

    def close(self) -> None:
        if self.live and self.total:
            self.stream.write("\n")
            self.stream.flush()
