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
