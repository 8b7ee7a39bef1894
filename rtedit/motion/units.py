"""Length units of motion data: the names rtedit knows, metres per unit, and the guess from a body's height.

A unit is a string: a named unit (``"m"``, ``"cm"``, ``"mm"``, ``"in"``,
``"ft"``), a multiple of one (``"5.6 cm"``: CMU's unit, 2.54/45 m), or
``"unknown"``. BVH states no unit, so a skeleton's is guessed from its
height (:func:`guess_units`) and ``--units`` on the command line sets it.
"""

from __future__ import annotations

import re

from rtedit.errors import MotionError

UNKNOWN = "unknown"
METRES = {"m": 1.0, "cm": 0.01, "mm": 0.001, "in": 0.0254, "ft": 0.3048}
# A standing adult measured as rtedit measures height (lowest ankle-chain joint to the highest head-chain
# joint, not the top of the skull): CMU 26.9 units of 2.54/45 m = 1.52 m, Bandai 135 cm.
BODY_HEIGHT_M = 1.53
BODY_HEIGHT_RANGE_M = (1.1, 2.1)  # a named unit that puts the body in this range is taken as it is
LENGTH_RANGE_M = (1e-6, 1e6)  # a unit beyond these is a typing slip (and 1e400 is inf)
A_LENGTH = f"a length of {LENGTH_RANGE_M[0]:g} to {LENGTH_RANGE_M[1]:g} m"
_UNIT = re.compile(r"^\s*(?:(\d+(?:\.\d*)?(?:e[-+]?\d+)?)\s*)?([a-z]+)\s*$", re.IGNORECASE)


def meters_per_unit(units: str) -> float | None:
    """Metres in one unit, or ``None`` for ``"unknown"``.

    Raises
    ------
    MotionError
        For a string that names no unit, or a unit not in :data:`LENGTH_RANGE_M`.
    """
    if units == UNKNOWN:
        return None
    m = _UNIT.match(str(units))
    if not m or m.group(2).lower() not in METRES:
        raise MotionError(f"unknown unit {units!r}: give m, cm, mm, in, ft or a multiple such as '5.6 cm'")
    factor = float(m.group(1)) if m.group(1) else 1.0
    metres = factor * METRES[m.group(2).lower()]
    if not is_length(metres):
        raise MotionError(f"unit {units!r} must be {A_LENGTH}")
    return metres


def is_length(metres: float) -> bool:
    """Whether a unit of ``metres`` is one rtedit takes: finite, in :data:`LENGTH_RANGE_M`."""
    lo, hi = LENGTH_RANGE_M
    return bool(lo <= metres <= hi)  # False for nan; inf is beyond hi


def check_units(units: str) -> str:
    """``units`` normalised (``"CM"`` -> ``"cm"``), refused when it names no unit."""
    if units == UNKNOWN:
        return units
    meters_per_unit(units)
    m = _UNIT.match(str(units))
    return f"{m.group(1)} {m.group(2).lower()}" if m.group(1) else m.group(2).lower()


def guess_units(height: float) -> str:
    """The unit of a body ``height`` units tall.

    A named unit when it makes the body 1.1 to 2.1 m (Bandai's centimetres),
    else the multiple of a centimetre that makes it :data:`BODY_HEIGHT_M`,
    two significant figures (CMU: ``"5.7 cm"``, Xia: ``"6.2 cm"``).
    """
    lo, hi = BODY_HEIGHT_RANGE_M
    for name in ("cm", "m", "mm", "in"):
        if lo <= height * METRES[name] <= hi:
            return name
    if not height > 0:
        return UNKNOWN
    guess = f"{float(f'{BODY_HEIGHT_M / height * 100:.2g}'):g} cm"
    return guess if is_length(METRES["cm"] * float(guess.split()[0])) else UNKNOWN  # a body of no size: no unit
