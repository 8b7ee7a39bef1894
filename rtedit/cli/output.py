"""What every subcommand prints the same way."""

from __future__ import annotations

import json
import sys


def print_json(obj) -> None:
    """``obj`` as indented JSON on stdout (numpy scalars as numbers)."""
    json.dump(obj, sys.stdout, indent=2, default=float)
    sys.stdout.write("\n")


def print_warnings(messages) -> None:
    """Recoverable problems (FastICA not converging, and what was done) on stderr."""
    for m in messages:
        print(f"rtedit: warning: {m}", file=sys.stderr)


def output_shown(path, n_frames: int) -> str:
    """How a message names what ``-o path`` wrote: a PLY sequence as its first file .. last (and how many)."""
    from rtedit.io.ply_files import frame_paths, is_sequence_path
    if not is_sequence_path(path):
        return str(path)
    files = frame_paths(path, n_frames)
    return files[0] if len(files) == 1 else f"{files[0]} .. {files[-1]} ({len(files)} files)"
