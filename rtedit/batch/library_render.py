"""``rtedit batch render``: a preview of every clip and the contact sheet that shows them."""

from __future__ import annotations

from pathlib import Path

from rtedit.batch import resumable
from rtedit.batch.clip_render import render_clip
from rtedit.batch.clips import output_paths
from rtedit.batch.contact_sheet import write_contact_sheet

INDEX = "index.html"


def outputs_for(clips: list, outdir: Path, kind: str, force: bool = False) -> list:
    """``outdir/<clip's path>.<kind>`` for every clip, after the refusals that need no worker (see
    :func:`rtedit.batch.clips.output_paths`, :func:`rtedit.batch.resumable.check_outdir`)."""
    outputs = output_paths(clips, outdir, suffix=f".{kind}")
    resumable.check_outdir(outdir, outputs, force)
    return outputs


def preview_library(client, clips: list, outputs: list, outdir: Path, size: tuple, kind: str = "png", *,
                    joint_map: dict | None = None, force: bool = False) -> dict:
    """A preview at each of ``outputs`` (:func:`outputs_for`) and ``outdir/index.html``.

    Returns
    -------
    dict
        ``done``, ``failed``, ``skipped`` and ``index`` (the contact sheet's path).
    """
    settings = {"render": {"size": list(size), "format": kind, "joint_map": joint_map or {}}}
    manifest, counts = resumable.run(client, render_clip, lambda job: (job.clip.path, str(job.output), size,
                                                                       joint_map),
                                     clips, outputs, outdir, settings, force=force)
    rows = [{"clip": c.rel, "output": str(out), **manifest.entries.get(c.rel, {})} for c, out in zip(clips, outputs)]
    index = write_contact_sheet(outdir / INDEX, rows, size[0])
    return {"done": counts.done, "failed": counts.failed, "skipped": counts.skipped,
            "errors": [r["error"] for r in rows if r.get("error")], "index": str(index)}
