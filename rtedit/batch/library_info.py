"""``rtedit batch info``: one table row per clip, streamed to disk as the workers finish them."""

from __future__ import annotations

from rtedit.batch import engine
from rtedit.batch.clip_info import COLUMNS, clip_info
from rtedit.batch.progress import ProgressBar
from rtedit.batch.tables import TableWriter
from rtedit.errors import RteditError


def index_library(client, clips: list, table_path, *, joint_map: dict | None = None, force: bool = False) -> dict:
    """Write the row of every clip to ``table_path`` (CSV or JSON Lines), in the order they finish.

    Returns
    -------
    dict
        ``clips``, ``failed`` (rows with an error) and ``frames`` (of the readable clips).
    """
    table = TableWriter(table_path, COLUMNS, force=force, inputs=tuple(c.path for c in clips))
    bar = ProgressBar(len(clips))
    frames = 0
    try:
        for clip, row in engine.stream(client, clip_info, clips, lambda c: (c.path, joint_map)):
            if isinstance(row, engine.Failure):
                row = dict.fromkeys(COLUMNS) | {"path": clip.path, "error": f"{clip.path}: {row.error}"}
            table.write(row)
            frames += row["frames"] or 0
            bar.step(bool(row["error"]))
        table.commit()
    except KeyboardInterrupt:
        table.discard()
        raise RteditError(f"interrupted: no table written ({bar.done + bar.failed} of {len(clips)} clips "
                          "read)") from None
    except BaseException:
        table.discard()
        raise
    finally:
        bar.close()
    return {"clips": len(clips), "failed": bar.failed, "frames": frames}
