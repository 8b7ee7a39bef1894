"""The progress bar on a terminal (a real pseudo-terminal), and none when stderr is not one."""

from __future__ import annotations

import os
import pty
import subprocess
import sys

from batch_runs import BLAS_ENV, rtedit


def test_a_terminal_shows_clips_done_failed_and_remaining(tmp_path):
    from rtedit.synth.library import write_library
    write_library(tmp_path / "lib", 5, cycles=1)
    (tmp_path / "lib" / "broken.bvh").write_text("nothing\n")
    leader, follower = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "rtedit", "batch", "info", str(tmp_path / "lib"), "-o",
                             str(tmp_path / "t.csv"), "--workers", "1"], stdout=subprocess.DEVNULL,
                            stderr=follower, env=os.environ | BLAS_ENV)
    os.close(follower)
    seen = b""
    while True:
        try:
            chunk = os.read(leader, 4096)
        except OSError:  # the terminal closed with the process
            break
        if not chunk:
            break
        seen += chunk
    os.close(leader)
    assert proc.wait(30) == 1
    text = seen.decode()
    assert "\r[" in text and "[" + "#" * 30 + "] 5 done, 1 failed, 0 remaining" in text, text
    assert "rtedit: error: " not in text.split("remaining")[0]  # the bar comes before the errors
    quiet = rtedit("batch", "info", tmp_path / "lib", "-o", tmp_path / "u.csv", "--workers", "1", check=False)
    assert "remaining" not in quiet.stderr
