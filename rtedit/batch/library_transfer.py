"""``rtedit batch transfer``: one style given to every clip of a library, resumably, with a summary table."""

from __future__ import annotations

from pathlib import Path

from rtedit.batch import resumable
from rtedit.batch.clip_transfer import COLUMNS, StyleSource, clip_settings, learn_style, transfer_clip
from rtedit.batch.clips import clip_seed, output_paths
from rtedit.io.input_hash import input_sha256
from rtedit.batch.tables import write_table
from rtedit.edit.settings import Settings
from rtedit.errors import RteditError
from rtedit.pipeline import load_inputs

SUMMARY = "summary.csv"


def outputs_for(clips: list, outdir: Path, source: StyleSource, force: bool = False) -> list:
    """The clips' outputs, after every refusal that needs no worker: outputs that collide or replace an
    input, existing files in a folder no batch wrote (without ``force``), a style file that cannot be read."""
    outputs = output_paths(clips, outdir)
    resumable.check_outdir(outdir, outputs, force)
    load_inputs(source.files)
    return outputs


def style_library(client, clips: list, outputs: list, outdir: Path, source: StyleSource, settings: Settings, *,
                  force: bool = False) -> dict:
    """Give every clip the style, writing ``outputs`` (:func:`outputs_for`) under ``outdir``.

    Each clip's seed comes from the settings' seed and its name (:func:`~rtedit.batch.clips.clip_seed`);
    with a neutral the style is learned once, on a worker, with the settings' seed, and handed to every
    task. The manifest keys the settings with the style's files' hashes, so a changed style redoes all.

    Returns
    -------
    dict
        ``done``, ``failed``, ``skipped`` and ``summary`` (the table's path).
    """
    roles = {"style": source.style, **({"neutral": source.neutral} if source.neutral else {})}
    record = {"transfer": settings.to_dict(), "style": {role: input_sha256(p) for role, p in roles.items()}}
    if source.neutral:
        style = client.submit(learn_style, source, settings, pure=False)
        try:  # a style that cannot be learned is one error before any clip, not one per clip
            style.result()
        except RteditError:
            raise
        except Exception as e:
            raise RteditError(f"no style could be learned from {source.neutral} and {source.style}: "
                              f"{type(e).__name__}: {e}") from None
    else:
        style = None

    def args(job):
        clip_own = settings if source.neutral else clip_settings(settings, clip_seed(settings.decomposition.seed,
                                                                                     job.clip.rel))
        return job.clip.path, str(job.output), source, clip_own, style

    manifest, counts = resumable.run(client, transfer_clip, args, clips, outputs, outdir, record, force=force)
    rows = [{"clip": c.rel, **manifest.entries.get(c.rel, {})} for c in clips]
    summary = write_table(outdir / SUMMARY, COLUMNS, rows)
    return {"done": counts.done, "failed": counts.failed, "skipped": counts.skipped,
            "errors": [r["error"] for r in rows if r.get("error")], "summary": str(summary)}
