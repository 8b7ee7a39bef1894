"""The valid values of every numeric command-line option: one table, :data:`RANGES`.

Parsing checks what it can: the ``type=`` functions here (:func:`number` and
the readers of composite values such as ``--scale I:A``) raise
:class:`argparse.ArgumentTypeError`, which ``main`` prints as one line with
exit status 2. What only the data can tell (``-k`` against the data's rank,
``--cutoff`` against the clip's Nyquist rate, frame ranges against the
clip's length, component numbers against the model) is checked right after
loading or fitting by the ``check_*`` functions, which raise
:class:`~rtedit.errors.RteditError` (exit status 1). Every message names the
option. The README's "Numeric options" table is this table in words.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass

from rtedit.edit.operations import MAX_FADE, MAX_GAIN
from rtedit.edit.settings import AMOUNT_LIMIT, MAX_BAND, MAX_LOOPS
from rtedit.errors import RteditError


@dataclass(frozen=True)
class Range:
    """The values one kind of number may take.

    Attributes
    ----------
    kind : int or float
        ``int`` reads whole numbers only; ``float`` reads finite numbers only.
    low, high : number or None
        Bounds, included unless ``low_open``; ``None`` is no bound.
    options : tuple of str
        Where the number is written (for messages and the README).
    low_open : bool
        ``low`` itself is not valid.
    why : str
        The reason for the bounds.
    after_loading : str
        What is checked once the data are read ("" for nothing).
    """

    kind: type
    low: float | None
    high: float | None
    options: tuple
    low_open: bool = False
    why: str = ""
    after_loading: str = ""

    def contains(self, value) -> bool:
        if self.low is not None and (value <= self.low if self.low_open else value < self.low):
            return False
        return self.high is None or value <= self.high

    def describe(self) -> str:
        """``a whole number from 1 to 100``, ``a finite number > 0`` and the like."""
        what = "a whole number" if self.kind is int else "a finite number"
        lo, hi = _text(self.low), _text(self.high)
        if self.low is not None and self.high is not None:
            if self.low_open:
                return f"{what} > {lo} and <= {hi}"
            return f"{what} from {lo} to {hi}"
        if self.low is not None:
            return f"{what} {'>' if self.low_open else '>='} {lo}"
        if self.high is not None:
            return f"{what} <= {hi}"
        return what


def _text(v) -> str:
    if v is None:
        return ""
    return str(v) if isinstance(v, int) else f"{v:g}"


RANGES: dict[str, Range] = {
    "k": Range(int, 1, None, ("-k",),
               after_loading="at most the data's independent directions of variance (never more than "
                             "min(frames, dims)); the message names frames and dims"),
    "variance": Range(float, 0, 1, ("--variance",), low_open=True, why="a share of the variance"),
    "seed": Range(int, 0, 2 ** 32 - 1, ("--seed",),
                  why="NumPy's generators take no negative seed; 32 bits are any seed's usual width and stay "
                      "exact in JSON projects"),
    "amount": Range(float, -AMOUNT_LIMIT, AMOUNT_LIMIT, ("--amount",),
                    why="lambda: 0 is the base, 1 the stylised motion, beyond is extrapolation; past ten times "
                        "the style difference no body takes the pose and clean-up cannot repair it"),
    "band": Range(int, 1, MAX_BAND, ("--band",),
                  why="DTW half-width in frames (widened to |n_a - n_b| + 1 when narrower); a million frames "
                      "(2.3 h at 120 fps) is wider than any clip, and the DTW's C code takes no bigger number"),
    "cutoff": Range(float, 0, None, ("--cutoff",), low_open=True,
                    why="Hz; 0 or less is no low-pass filter (use --no-filter for that)",
                    after_loading="below the Nyquist rate, half the base clip's frame rate "
                                  "(60 Hz at 120 fps); the message names the frame rate"),
    "fade": Range(float, 0, MAX_FADE, ("--fade",),
                  why="seconds; a ramp never takes more than half its range, and an hour keeps "
                      "fade x fps a countable number of frames"),
    "component": Range(int, 1, None, ("--scale I", "--zero I", "--translate I", "--replace I", "--component"),
                       why="components are numbered from 1",
                       after_loading="at most the number of components"),
    "factor": Range(float, -MAX_GAIN, MAX_GAIN, ("--scale I:A",),
                    why="0 mutes, a negative factor flips; sources have unit variance, so 1000 already moves "
                        "joints by a thousand times their usual excursion, and far beyond squares overflow "
                        "(1e308) and the filter and the fit of rotations fail"),
    "offset": Range(float, -MAX_GAIN, MAX_GAIN, ("--translate I:C",),
                    why="standard deviations of the component; bounded as --scale is"),
    "frame": Range(int, 0, None, ("--range", "--style-range", "--replace I:S0:S1:D0", "--scale I:A@F", "--frame"),
                   why="frames are numbered from 0; ranges are half-open START:END with START < END",
                   after_loading="inside the clip: END at most its frame count, a replace's copy "
                                 "S0:S1 onto D0 ends by the clip's end, --frame and a scale's frame F "
                                 "below the frame count"),
    "fps": Range(float, 1, 240, ("--fps",), why="video frame rate; what players and GIF timing handle"),
    "size": Range(int, 16, 8192, ("--size WxH",), why="pixels each way; 8192 is a common GL texture limit"),
    "yaw": Range(float, -360, 360, ("--camera yaw=",), why="degrees; one turn either way"),
    "pitch": Range(float, -89, 89, ("--camera pitch=",),
                   why="degrees; at +-90 the camera looks along the up axis, has no up direction and "
                       "draws nothing"),
    "zoom": Range(float, 0.01, 100, ("--camera zoom=",),
                  why="divides the fitted camera distance: 0 divides by zero, and a hundred times either way "
                      "makes the figure a dot or puts the camera inside it"),
    "particles": Range(int, 1, 1_000_000, ("--particles",),
                       why="the built-in explosion's particles; a million over 120 frames are 2.9 GB of positions"),
    "cycles": Range(int, 1, 100, ("--cycles",),
                    why="gait cycles per built-in clip; 100 cycles (about two minutes) bound time and memory"),
    "loop": Range(int, 1, MAX_LOOPS, ("--loop",),
                  why="cycles to tile a looped base clip to (its first and last frames the same pose)"),
}


def read(name: str, text: str, what: str | None = None):
    """``text`` as the number ``RANGES[name]`` describes, else :class:`argparse.ArgumentTypeError`.

    ``what`` names the part of a composite value (``factor A``) in the message.
    """
    r = RANGES[name]
    label = f"{what} " if what else ""
    try:
        value = int(text) if r.kind is int else float(text)
    except (TypeError, ValueError):
        raise argparse.ArgumentTypeError(f"{label}must be {r.describe()}, got {text!r}") from None
    if r.kind is float and not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{label}must be {r.describe()}, got {text!r}")
    if not r.contains(value):
        raise argparse.ArgumentTypeError(f"{label}must be {r.describe()}, got {text!r}")
    return value


def number(name: str):
    """The ``type=`` function of an option that is one number of ``RANGES[name]``."""
    def parse(text: str):
        return read(name, text)
    parse.__name__ = name
    return parse


def _split(text: str, n: int, option: str, form: str) -> list[str]:
    bits = text.split(":")
    if len(bits) != n:
        raise argparse.ArgumentTypeError(f"{option} expects {n} numbers separated by ':' ({form}), got {text!r}")
    return bits


def frame_range(text: str) -> tuple[int, int]:
    """``START:END``, half-open, ``0 <= START < END``."""
    try:
        a, b = text.split(":")
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected START:END (frames, half-open), got {text!r}") from None
    start, stop = read("frame", a, "START"), read("frame", b, "END")
    if stop <= start:
        raise argparse.ArgumentTypeError(f"frame range {text!r} must have 0 <= START < END")
    return start, stop


def component(text: str) -> int:
    """A component number, from 1."""
    return read("component", text, "component")


def components(text: str):
    """``auto`` or component numbers ``2`` / ``2,3`` (returned 0-based)."""
    if text == "auto":
        return "auto"
    return tuple(read("component", c, "each component") - 1 for c in text.split(","))


def scale(text: str) -> tuple[int, float, int | None]:
    """``I:A`` or ``I:A@F``: component I (from 1), factor A, and the frame F it scales about (or ``None``)."""
    body, at, frame = text.partition("@")
    if at and not frame:
        raise argparse.ArgumentTypeError(f"--scale expects I:A or I:A@F (F the frame it scales about), got {text!r}")
    i, a = _split(body, 2, "--scale", "I:A or I:A@F")
    return (read("component", i, "component I"), read("factor", a, "factor A"),
            read("frame", frame, "frame F") if at else None)


def translate(text: str) -> tuple[int, float]:
    """``I:C``: component I (from 1) and C standard deviations."""
    i, c = _split(text, 2, "--translate", "I:C")
    return read("component", i, "component I"), read("offset", c, "offset C")


def replace(text: str) -> tuple[int, int, int, int]:
    """``I:S0:S1:D0``: copy frames S0:S1 of component I (from 1) onto the frames from D0."""
    i, s0, s1, d0 = _split(text, 4, "--replace", "I:SRC_START:SRC_END:DST_START")
    i, s0, s1, d0 = (read("component", i, "component I"), read("frame", s0, "SRC_START"),
                     read("frame", s1, "SRC_END"), read("frame", d0, "DST_START"))
    if s1 <= s0:
        raise argparse.ArgumentTypeError(f"source frames {s0}:{s1} must have SRC_START < SRC_END")
    return i, s0, s1, d0


def size(text: str) -> tuple[int, int]:
    """``WIDTHxHEIGHT`` in pixels."""
    r = RANGES["size"]
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT such as 1280x720, got {text!r}") from None
    if not (r.contains(w) and r.contains(h)):
        raise argparse.ArgumentTypeError(f"size {text!r} must be between {r.low} and {r.high} pixels each way")
    return w, h


# After loading -----------------------------------------------------------------------------------------------

def allowed_components(x) -> int:
    """The most components a matrix holds: its independent directions of variance (as FastICA's whitening counts)."""
    from rtedit.decompose.fastica import principal_variances
    _, variances, _ = principal_variances(x)
    if variances.size == 0:
        return 0
    return int((variances > 1e-12 * max(float(variances[0]), 1e-300)).sum())


def check_k(k: int, x, option: str = "-k", what: str = "the data") -> None:
    """Raise :class:`RteditError` naming ``option`` when ``x`` cannot hold ``k`` components."""
    n, d = x.shape
    allowed = allowed_components(x)
    if k > allowed:
        raise RteditError(f"{option} {k}: {what} ({n} frames x {d} dims) hold {allowed} independent directions "
                          f"of variance, so at most {allowed} components")


def fit(data: list, settings, names: tuple | None = None, option: str = "-k"):
    """:func:`rtedit.pipeline.decompose`; a ``k`` the data cannot hold is one line naming ``option``.

    The rank is only computed when fitting fails, so a good ``k`` costs nothing.
    """
    from rtedit import pipeline
    try:
        return pipeline.decompose(data, settings, names)
    except (RteditError, ValueError):
        k = settings.decomposition.n_components
        if k is not None:
            fd = pipeline.features_of(data, settings, names)
            check_k(k, fd.x, option, f"the {fd.representation} data")
        raise


def fit_for_transfer(data: list, settings, names: tuple, components) -> object:
    """:func:`fit`, its warnings printed, then ``--component`` (0-based indices or ``"auto"``) checked
    against the fitted model: the one start of every transfer command (skeletons, faces, particles)."""
    from rtedit.cli.output import print_warnings
    fitted = fit(data, settings, names)
    print_warnings(fitted.warnings)
    if components != "auto":
        text = ",".join(str(c + 1) for c in components)
        for c in components:
            check_component("--component", text, c + 1, fitted.model.n_components_)
    return fitted


def check_cutoff(cutoff: float, motion, name: str) -> None:
    """The low-pass cutoff must be below the Nyquist rate of the clip it filters."""
    fps = float(getattr(motion, "fps", 0.0) or 0.0)
    if fps > 0 and cutoff >= fps / 2:
        raise RteditError(f"--cutoff {cutoff:g} Hz must be below the Nyquist rate of {name}, {fps / 2:g} Hz "
                          f"(half its {fps:g} fps)")


def check_frames(option: str, frames, n: int, what: str, start: int = 0) -> None:
    """A half-open range given with ``option`` must lie inside ``start:n`` of ``what``."""
    a, b = frames
    if a < start or b > n:
        raise RteditError(f"{option} {a}:{b} is outside {what}: it has frames {start}:{n}")


def check_component(option: str, text: str, number_from_1: int, k: int) -> None:
    if number_from_1 > k:
        raise RteditError(f"{option} {text}: component {number_from_1} does not exist (the model has {k})")
