"""One clip of ``rtedit batch transfer``: the same pipeline calls as ``rtedit transfer`` makes, on a worker.

With a style clip alone, each clip is joined with it and decomposed (with
its own seed, :func:`rtedit.batch.clips.clip_seed`); with a neutral, the
style is learned once (:func:`learn_style`) and each clip projected into it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path

from rtedit.batch.clip_info import error_text
from rtedit.edit.settings import Settings

COLUMNS = ("clip", "seed", "components", "trunk_lean_before", "trunk_lean_after", "knee_flexion_before",
           "knee_flexion_after", "foot_slide_before", "foot_slide_after", "seconds", "output", "error")
"""The summary table's columns: angles in degrees, foot slide in cm/s for a 1.7 m body (before and after
the foot clean-up), the time the clip took in seconds."""


@dataclass(frozen=True)
class StyleSource:
    """The style every clip is given.

    Attributes
    ----------
    style : str
        The style clip.
    neutral : str or None
        The same content without the style (``--style-neutral``): the style is learned from the pair.
    """

    style: str
    neutral: str | None = None

    @property
    def files(self) -> tuple:
        return (self.style,) + ((self.neutral,) if self.neutral else ())


def clip_settings(settings: Settings, seed: int) -> Settings:
    """The settings of one clip: the batch's with the clip's own seed."""
    return replace(settings, decomposition=replace(settings.decomposition, seed=seed))


def _names(paths) -> tuple:
    return tuple(Path(p).name for p in paths)


def learn_style(source: StyleSource, settings: Settings):
    """The style learned from the neutral and the style clip (as ``rtedit transfer --style-neutral`` learns
    it; the base it would also be given plays no part in the fit)."""
    from rtedit import pipeline
    files = (source.style,) + source.files
    return pipeline.decompose(pipeline.load_inputs(files), settings, _names(files)).style


def transfer_clip(path: str, output: str, source: StyleSource, settings: Settings, style=None) -> dict:
    """Give the clip at ``path`` the style and write the result atomically to ``output``.

    Parameters
    ----------
    path, output : str
    source : StyleSource
    settings : Settings
        The clip's own (:func:`clip_settings`).
    style : StyleModel, optional
        The learned style, with a neutral (:func:`learn_style`).

    Returns
    -------
    dict
        The summary row (:data:`COLUMNS`) with ``output_sha256``, or with ``error`` for a clip that
        cannot be given the style (unreadable, roles that do not match the style's skeleton, ...).
    """
    from rtedit import pipeline
    from rtedit.io.input_hash import input_sha256
    from rtedit.errors import RteditError
    from rtedit.io import save
    from rtedit.motion.motion import Motion
    start = time.perf_counter()
    row = {"seed": settings.decomposition.seed}
    inputs = (path,) + source.files
    try:
        data = pipeline.load_inputs(inputs)
        if not isinstance(data[0], Motion):
            raise RteditError("not a skeleton: batch transfer gives skeletal clips a style (rtedit transfer takes "
                              "marker takes and particles one at a time)")
        if style is None:
            fitted = pipeline.decompose(data, settings, _names(inputs))
            model, style = fitted.model, fitted.style
        else:
            model = style.model
        result = pipeline.produce(model, (), settings, data, style=style).transfer
        save(result.motion, output, force=True, inputs=inputs)
    except (RteditError, ValueError, ArithmeticError, MemoryError, OSError) as e:
        return row | {"error": error_text(path, e), "seconds": time.perf_counter() - start}
    s = result.summary()
    row.update(components=s["components"], seconds=time.perf_counter() - start, output=str(output),
               output_sha256=input_sha256(output))
    for key in ("trunk_lean", "knee_flexion"):
        row[f"{key}_before"], row[f"{key}_after"] = s["base"][key], s["result"][key]
    row["foot_slide_before"] = s["foot_slide_before"]["cm_per_s"]
    row["foot_slide_after"] = s["foot_slide_after"]["cm_per_s"]
    return row
