"""Tables a batch writes, CSV or JSON Lines by the file's suffix, row by row as results arrive."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

from rtedit.errors import RteditError
from rtedit.io.safe_write import PendingFile

SUFFIXES = (".csv", ".jsonl")


def table_kind(path) -> str:
    """``csv`` or ``jsonl`` for a table's path; anything else is refused."""
    suffix = Path(path).suffix.lower()
    if suffix not in SUFFIXES:
        raise RteditError(f"{path}: a table is written as .csv or .jsonl (JSON Lines)")
    return suffix[1:]


def _finite(v):
    return None if isinstance(v, float) and not math.isfinite(v) else v


def _cell(v):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (list, tuple)):
        return " ".join(map(str, v))
    return v


class TableWriter:
    """Rows written as they come to a temporary file, renamed onto the table by :meth:`commit`.

    Parameters
    ----------
    path : str or Path
        ``.csv`` or ``.jsonl``.
    columns : sequence of str
        The CSV's header and column order (JSON Lines rows keep these keys, in this order).
    force : bool
    inputs : tuple
        Files the table must not replace.
    """

    def __init__(self, path, columns, *, force: bool = False, inputs: tuple = ()):
        self.kind = table_kind(path)
        self.columns = tuple(columns)
        self.pending = PendingFile(path, force=force, inputs=inputs)
        self.file = open(self.pending.tmp, "w", encoding="utf-8", newline="")
        self.csv = csv.writer(self.file, lineterminator="\n") if self.kind == "csv" else None
        if self.csv:
            self.csv.writerow(self.columns)

    def write(self, row: dict) -> None:
        if self.csv:
            self.csv.writerow([_cell(row.get(c)) for c in self.columns])
        else:
            self.file.write(json.dumps({c: _finite(row.get(c)) for c in self.columns}, allow_nan=False) + "\n")
        self.file.flush()

    def commit(self) -> Path:
        self.file.close()
        return self.pending.commit()

    def discard(self) -> None:
        self.file.close()
        self.pending.discard()


def write_table(path, columns, rows, *, force: bool = True) -> Path:
    """All of ``rows`` at once (see :class:`TableWriter`)."""
    table = TableWriter(path, columns, force=force)
    try:
        for row in rows:
            table.write(row)
        return table.commit()
    except BaseException:
        table.discard()
        raise
