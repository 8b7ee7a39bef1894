"""USD stages as rtedit writes and reads them: the optional ``pxr`` import, stage metadata, validation.

Every stage rtedit writes has its up axis (Y: rtedit's data are Y up),
``metersPerUnit`` from the data's units (:mod:`rtedit.motion.units`;
centimetres, USD's own fallback, when they are unknown), a ``defaultPrim``
``/Root``, ``timeCodesPerSecond`` and ``framesPerSecond`` equal to the frame
rate, and frames at time codes ``0 .. n_frames - 1``. ``pxr`` (the
``usd-core`` package, ``pip install -e ".[usd]"``) is imported here only, and
only when a USD file is written or read.
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
from pathlib import Path

import numpy as np

from rtedit.errors import FileFormatError, MotionError, OutputPathError
from rtedit.motion.units import A_LENGTH, METRES, UNKNOWN, guess_units, is_length, meters_per_unit

SUFFIXES = (".usd", ".usda", ".usdc")
ROOT = "/Root"
UNKNOWN_METERS_PER_UNIT = 0.01


class UsdUnavailableError(OutputPathError):
    """USD was asked for and ``pxr`` is not installed."""


def pxr(path=None):
    """The ``pxr`` package's modules used here, imported on first use (``path``: the file it is for).

    Raises
    ------
    UsdUnavailableError
        One line saying what to install.
    """
    try:
        from pxr import Gf, Sdf, Usd, UsdGeom, UsdSkel, Vt
    except ImportError:
        where = f"{path}: " if path is not None else ""
        raise UsdUnavailableError(f'{where}USD files need usd-core: pip install -e ".[usd]"') from None
    return Gf, Sdf, Usd, UsdGeom, UsdSkel, Vt


def stage_units(units: str, height: float | None = None) -> float:
    """``metersPerUnit`` for data in ``units`` (guessed from ``height`` when unknown and given)."""
    if units == UNKNOWN and height is not None:
        units = guess_units(height)
    mpu = meters_per_unit(units)
    return UNKNOWN_METERS_PER_UNIT if mpu is None else mpu


def units_from_meters(mpu: float) -> str:
    """The unit string of a stage's ``metersPerUnit`` (``0.01`` -> ``"cm"``, ``0.0564`` -> ``"5.64 cm"``)."""
    for name, value in METRES.items():
        if abs(mpu - value) <= 1e-9 * value:
            return name
    return f"{mpu * 100:.6g} cm"


def new_stage(path: str, *, fps: float, n_frames: int, meters_per_unit: float):
    """An empty stage at ``path`` (a temporary name: the caller renames it) with rtedit's metadata.

    Returns
    -------
    stage : Usd.Stage
    root : Usd.Prim
        ``/Root``, an Xform, the default prim.
    """
    _, _, Usd, UsdGeom, _, _ = pxr()
    stage = Usd.Stage.CreateNew(path)
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y)
    UsdGeom.SetStageMetersPerUnit(stage, float(meters_per_unit))
    stage.SetTimeCodesPerSecond(float(fps))
    stage.SetFramesPerSecond(float(fps))
    stage.SetStartTimeCode(0)
    stage.SetEndTimeCode(max(n_frames - 1, 0))
    root = UsdGeom.Xform.Define(stage, ROOT).GetPrim()
    stage.SetDefaultPrim(root)
    return stage, root


def write_stage(path, fill, *, fps: float, n_frames: int, meters_per_unit: float,
                force: bool = False, inputs: tuple = ()) -> None:
    """Write a stage atomically: ``fill(stage, root)`` defines its prims under ``/Root``."""
    from rtedit.io.safe_write import write_atomic
    suffix = Path(path).suffix.lower()
    if suffix not in SUFFIXES:
        raise OutputPathError(f"{path}: a USD file ends in {', '.join(SUFFIXES)}")

    def write(tmp: str):
        os.remove(tmp)  # USD makes the layer itself
        stage, root = new_stage(tmp, fps=fps, n_frames=n_frames, meters_per_unit=meters_per_unit)
        fill(stage, root)
        stage.GetRootLayer().Save()

    write_atomic(path, write, force=force, inputs=inputs, suffix=suffix)


@contextlib.contextmanager
def time_samples(stage):
    """``put(path, frame, value)`` for authoring many time samples: straight into the root layer
    with change processing held until the block ends (three times faster than ``attribute.Set``).
    ``path`` is an existing attribute's (``Create...Attr().GetPath()``, taken once: asking a
    ``Usd.Attribute`` for it per sample costs as much as the sample), the values of its type."""
    _, Sdf, _, _, _, _ = pxr()
    with Sdf.ChangeBlock():
        yield stage.GetRootLayer().SetTimeSample


@contextlib.contextmanager
def reading(path):
    """Around reading a stage: USD's own errors as one :class:`FileFormatError` line, and the
    warnings its C++ prints to the process's stderr (several lines each) kept off it."""
    pxr(path)
    from pxr import Tf
    with _stderr_held():
        try:
            yield
        except Tf.ErrorException as e:
            raise usd_error(str(e), path) from None


def open_stage(path: str):
    """A stage read from ``path``; a file USD cannot read raises :class:`FileFormatError`."""
    _, _, Usd, _, _, _ = pxr(path)
    with reading(path):
        stage = Usd.Stage.Open(os.fspath(path))
    if stage is None:
        raise FileFormatError("USD cannot read it", path)
    return stage


def usd_error(text: str, path) -> FileFormatError:
    """USD's errors about the file at ``path`` as one line: the words of its first error (``Error in 'fn'
    at line N in file F : 'words'``, without the C++ place), at the line and column USD gives
    (``F:4:1: parse error ...``) when it names a place in this file."""
    words = usd_message(text)
    place = re.match(r"^(.*?):(\d+):(\d+): (.*)$", words, flags=re.DOTALL)
    if place and _same_file(place.group(1), path):
        return FileFormatError(f"USD cannot read it: {place.group(4)}", path, int(place.group(2)),
                               int(place.group(3)))
    return FileFormatError(f"USD cannot read it: {words}", path)


def usd_message(text: str) -> str:
    """The words of USD's first error, on one line, C++ names without their namespaces."""
    quoted = re.findall(r" : '(.*?)'\s*(?=\n\s*Error in |\Z)", text, flags=re.DOTALL)
    words = quoted[0] if quoted else next((s.strip() for s in text.splitlines() if s.strip()), "unreadable")
    words = re.sub(r"^Failed verification: ' (.*) ' -- ", "", words, flags=re.DOTALL)
    return " ".join(re.sub(r"\b(?:\w+::)+", "", words).split())


def _same_file(named: str, path) -> bool:
    try:
        return os.path.samefile(named, path)
    except OSError:
        return False


@contextlib.contextmanager
def _stderr_held():
    saved = os.dup(2)
    with tempfile.TemporaryFile() as held:
        os.dup2(held.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)


def stage_rate(stage, times=()) -> float:
    """Frames per second of samples at time codes ``times``: the stage's ``timeCodesPerSecond``
    (Blender writes its scene's rate there; USD's fallback 24), over the codes between samples
    when they are evenly more than one apart."""
    rate = float(stage.GetTimeCodesPerSecond())
    steps = np.diff(np.asarray(times, dtype=np.float64))
    if len(steps) and np.allclose(steps, steps[0], rtol=1e-6) and steps[0] > 0:
        return rate / float(steps[0])
    return rate


def stage_meters(stage) -> float:
    """The stage's ``metersPerUnit`` (USD's fallback, 0.01, when unset).

    Raises
    ------
    MotionError
        When it is no length rtedit takes (:func:`rtedit.motion.units.is_length`).
    """
    _, _, _, UsdGeom, _, _ = pxr()
    metres = float(UsdGeom.GetStageMetersPerUnit(stage))
    if not is_length(metres):
        raise MotionError(f"metersPerUnit {metres:g} is not {A_LENGTH}")
    return metres


def to_rtedit(stage, prim, time) -> np.ndarray:
    """The 4x4 matrix (column vectors) taking a prim's own coordinates to rtedit's Y-up world:
    its local-to-world transform at ``time``, then Z up turned to Y up when the stage is Z up
    (Blender writes Z up), ``(x, y, z) -> (x, z, -y)``."""
    _, _, Usd, UsdGeom, _, _ = pxr()
    world = np.array(UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode(time))).T
    if UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z:
        world = np.array([[1.0, 0, 0, 0], [0, 0, 1, 0], [0, -1, 0, 0], [0, 0, 0, 1]]) @ world
    return world


def transformed(points: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """``points`` of shape (..., 3) through a 4x4 column-vector ``matrix``."""
    return points @ matrix[:3, :3].T + matrix[:3, 3]


def validation_errors(path: str) -> list:
    """What USD's own validators (every registered one) say is an error in the file, one string each."""
    _, _, Usd, _, _, _ = pxr()
    from pxr import UsdValidation
    context = UsdValidation.ValidationContext(UsdValidation.ValidationRegistry().GetOrLoadAllValidators())
    stage = Usd.Stage.Open(os.fspath(path))
    return [f"{e.GetName()}: {e.GetMessage()}" for e in context.Validate(stage)
            if e.GetType() == UsdValidation.ValidationErrorType.Error]
