"""Exporting the main view's characters as MP4 or GIF from the editor without slowing it.

The export is ``rtedit render`` on the shown motions, run in a process of its
own at a lower priority: the editor's interface keeps its frame rate (on a
software rasteriser a 1280x720 MSAA video frame costs more than a whole
interface frame), and the video is the same, frame for frame, as the command
line makes. It writes into a :class:`~rtedit.io.safe_write.PendingFile`
renamed into place when complete; a failure or a cancel removes the temporary
file and leaves any existing output untouched.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

from rtedit.io import save
from rtedit.io.safe_write import PendingFile, check_output
from rtedit.render import encode

NICENESS = 10   # below the editor, so that the interface is scheduled first


class VideoExport:
    """One running export; call :meth:`step` once per GUI frame until :attr:`done`.

    Parameters
    ----------
    items : list of Motion or PointMotion
        Drawn side by side, in lanes, in the colours of A, B and the result.
    labels : list of str
        One per item.
    path : str
        An ``.mp4`` or ``.gif`` output.
    inputs : tuple of paths
        Files the output must not replace.
    force : bool
        Allow replacing an existing output.
    """

    def __init__(self, items: list, labels: list, path: str, *, inputs: tuple = (), force: bool = False):
        kind = encode.output_format(path)
        if kind == "png":
            raise ValueError("a PNG is a single frame: use the PNG export")
        check_output(path, force=force, inputs=inputs)  # a bad name fails before anything is built
        self.total = encode.frame_count(max(m.duration for m in items), encode.DEFAULT_FPS[kind])
        self.done_frames = 0
        self.done = False
        self.error = None
        self.folder = tempfile.mkdtemp(prefix="rtedit-export-")
        files = []
        for i, (item, label) in enumerate(zip(items, labels)):
            folder = Path(self.folder) / str(i)  # the file's stem is the label rtedit render draws
            folder.mkdir()
            files.append(str(folder / (label.replace("/", "-") + (".bvh" if hasattr(item, "skeleton") else ".npz"))))
            save(item, files[-1])
        self.file = PendingFile(path, force=force, inputs=inputs)
        self.out = self.file.path
        # The process writes inside the private folder, so a cancel (a kill) leaves nothing behind.
        self.video = str(Path(self.folder) / f"video.{kind}")
        env = dict(os.environ, RTEDIT_PROGRESS="lines")
        self.process = subprocess.Popen(
            [sys.executable, "-m", "rtedit", "render", *files, "-o", self.video],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env,
            preexec_fn=(lambda: os.nice(NICENESS)) if hasattr(os, "nice") else None)
        self.last_line = ""
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for line in self.process.stderr:
            line = line.strip()
            if line.startswith("frame ") and "/" in line:
                self.done_frames = int(line.split()[1].split("/")[0])
            elif line:
                self.last_line = line

    @property
    def progress(self) -> float:
        return self.done_frames / max(self.total, 1)

    def step(self) -> None:
        """Finish once the export process has ended: rename into place, or report its error."""
        if self.done or self.process.poll() is None:
            return
        self._reader.join(timeout=5)
        if self.process.returncode == 0:
            try:
                shutil.copyfile(self.video, self.file.tmp)
                self.file.commit()
            except OSError as e:  # disk full, folder gone: report, keep the editor
                self.error = f"{self.out}: export failed ({e.strerror})"
                self.file.discard()
        else:
            self.error = f"{self.out}: export failed ({self.last_line or f'exit {self.process.returncode}'})"
            self.file.discard()
        self._finish()

    def cancel(self) -> None:
        if not self.done:
            self.process.kill()
            self.process.wait()
            self.file.discard()
            self._finish()

    def _finish(self) -> None:
        self.done = True
        shutil.rmtree(self.folder, ignore_errors=True)
