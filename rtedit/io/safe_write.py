"""Writing outputs safely: never over an input, never over a file without ``force``,
and always through a temporary name renamed into place."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Callable

from rtedit.errors import OutputPathError


def check_output(path: str | os.PathLike, *, force: bool = False, inputs: tuple = ()) -> Path:
    """Resolve ``path`` and refuse it if it is an input or exists (without ``force``)."""
    out = Path(path).expanduser().resolve()
    for inp in inputs:
        if out == Path(inp).expanduser().resolve():
            raise OutputPathError(f"{path}: output would replace the input file; choose another name")
    if out.is_dir():
        raise OutputPathError(f"{path}: is a folder, expected a file name")
    if out.exists() and not force:
        raise OutputPathError(f"{path}: file exists; use --force to overwrite it")
    if not out.parent.is_dir():
        raise OutputPathError(f"{path}: folder {out.parent} does not exist")
    if not os.access(out.parent, os.W_OK):
        raise OutputPathError(f"{path}: folder {out.parent} is not writable")
    return out


def write_atomic(path: str | os.PathLike, write: Callable[[str], None], *,
                 force: bool = False, inputs: tuple = (), suffix: str = "") -> Path:
    """Call ``write(tmp_path)``, then rename the temporary file onto ``path``."""
    out = check_output(path, force=force, inputs=inputs)
    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", suffix=suffix or out.suffix, dir=out.parent)
    os.close(fd)
    try:
        write(tmp)
        # mkstemp makes the file private; outputs get the usual permissions of new files.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, out)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return out


def write_text(path: str | os.PathLike, text: str, *, force: bool = False, inputs: tuple = ()) -> Path:
    """Write text with LF line endings, atomically."""
    def write(tmp: str):
        with open(tmp, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
    return write_atomic(path, write, force=force, inputs=inputs)
