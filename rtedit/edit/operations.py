"""Editing operations of the paper's Section 5 as small, JSON-serialisable records.

Every record acts on the working sources ``u'`` (frames x k) and, for
copy-and-add, on an extra feature-space term. Records address the *shown*
components: after a merge, the merged components are one shown component
(placed where its lowest member was) and later records number them so.
Records are 0-based (the command line and GUI add 1).

Ranged records hold inside ``frames = (start, stop)`` (half-open), with a
cosine ramp of ``fade`` seconds inside each end of the range that does not
touch the clip's ends, so that no pop appears.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from rtedit.errors import RteditError


class EditError(RteditError):
    """An edit record does not fit the decomposition it is applied to."""


def window(n_frames: int, frames: tuple[int, int] | None, fade_frames: int) -> np.ndarray:
    """Weights of a ranged edit: 1 inside the range, cosine ramps at its inner ends.

    Returns
    -------
    ndarray of shape (n_frames,)
    """
    w = np.zeros(n_frames)
    if frames is None:
        w[:] = 1.0
        return w
    start, stop = _check_range(frames, n_frames)
    w[start:stop] = 1.0
    length = stop - start
    ramp = int(min(max(fade_frames, 0), length // 2))
    if ramp > 0:
        up = 0.5 - 0.5 * np.cos(np.pi * (np.arange(ramp) + 1) / (ramp + 1))
        if start > 0:
            w[start:start + ramp] = up
        if stop < n_frames:
            w[stop - ramp:stop] = up[::-1]
    return w


def _whole(v, least: int) -> bool:
    return isinstance(v, (int, np.integer)) and not isinstance(v, bool) and v >= least


def _real(v) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool) and np.isfinite(v)


def _check_range(frames, n_frames: int) -> tuple[int, int]:
    start, stop = int(frames[0]), int(frames[1])
    if not (0 <= start < stop <= n_frames):
        raise EditError(f"frame range {start}:{stop} is outside 0:{n_frames}")
    return start, stop


@dataclass(frozen=True)
class Groups:
    """Shown components: each a tuple of (model component, weight) pairs."""

    members: tuple

    @classmethod
    def identity(cls, k: int) -> "Groups":
        return cls(tuple(((i, 1.0),) for i in range(k)))

    @property
    def components(self) -> list[list[int]]:
        """The model components of each shown component."""
        return [[i for i, _ in g] for g in self.members]

    def of(self, shown: int) -> tuple:
        if not 0 <= shown < len(self.members):
            raise EditError(f"component {shown + 1} does not exist (there are {len(self.members)})")
        return self.members[shown]


@dataclass(frozen=True)
class EditContext:
    """What records need besides the sources: frame rate, models for copy-and-add."""

    fps: float
    mixing: np.ndarray
    load_model: object = None  # callable(path) -> MotionICA


MAX_GAIN = 1e3      # |scale|, |translate| (standard deviations), |gain|: sources have unit variance
MAX_FADE = 3600.0   # seconds


@dataclass(frozen=True)
class Edit:
    """Base of the records; ``op`` names the kind in JSON.

    Every record checks its own fields when made (from the command line, the
    editor or a project file), so a bad value is refused with its name before
    anything is computed.
    """

    op = ""

    def __post_init__(self):
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        for name in ("component", "target"):
            if name in values and not _whole(values[name], 0):
                raise EditError(f"{self.op}: {name} must be a whole number >= 0, not {values[name]!r}")
        for name in ("factor", "amount", "gain"):
            if name in values and not (_real(values[name]) and abs(values[name]) <= MAX_GAIN):
                raise EditError(f"{self.op}: {name} must be a finite number from {-MAX_GAIN:g} to {MAX_GAIN:g}, "
                                f"not {values[name]!r}")
        if values.get("anchor") is not None and not _whole(values["anchor"], 0):
            raise EditError(f"{self.op}: anchor must be a frame number >= 0 (or none), not {values['anchor']!r}")
        if "fade" in values and not (_real(values["fade"]) and 0 <= values["fade"] <= MAX_FADE):
            raise EditError(f"{self.op}: fade must be 0 to {MAX_FADE:g} seconds, not {values['fade']!r}")
        for name in ("frames", "source"):
            r = values.get(name)
            if r is not None and not (len(r) == 2 and _whole(r[0], 0) and _whole(r[1], 1) and r[0] < r[1]):
                raise EditError(f"{self.op}: {name} must be [start, stop] with 0 <= start < stop, not {list(r)!r}")
        if "components" in values and not all(_whole(c, 0) for c in values["components"]):
            raise EditError(f"{self.op}: components must be whole numbers >= 0, not {list(values['components'])!r}")
        weights = values.get("weights")
        if weights is not None and not all(_real(w) and abs(w) <= MAX_GAIN for w in weights):
            raise EditError(f"{self.op}: weights must be finite numbers from {-MAX_GAIN:g} to {MAX_GAIN:g}, "
                            f"not {list(weights)!r}")

    def to_dict(self) -> dict:
        d = {"op": self.op}
        for f in fields(self):
            v = getattr(self, f.name)
            d[f.name] = list(v) if isinstance(v, tuple) else v
        return d

    def apply(self, u: np.ndarray, extra: np.ndarray, groups: Groups, ctx: EditContext):
        """Return ``(u', extra', groups')``; inputs are not modified."""
        raise NotImplementedError

    def _fade(self, ctx: EditContext) -> int:
        return int(round(getattr(self, "fade", 0.0) * ctx.fps))


class _Ranged(Edit):
    """An edit of one shown component's members, weighted by the range window."""

    def apply(self, u, extra, groups, ctx):
        w = window(u.shape[0], self.frames, self._fade(ctx))
        u = u.copy()
        for i, weight in groups.of(self.component):
            u[:, i] = self._change(u[:, i], weight, w)
        return u, extra, groups

    def _change(self, column: np.ndarray, weight: float, w: np.ndarray) -> np.ndarray:
        """The member's new sources; ``weight`` is its share in a merge, ``w`` the window."""
        raise NotImplementedError


@dataclass(frozen=True)
class Scale(_Ranged):
    """``u_i' = a u_i`` (5.1.1); ``a = 0`` zeroes the component.

    With an ``anchor`` frame ``F`` the scale is about that frame's value,
    ``u_i' = u_i(F) + a (u_i - u_i(F))``, so frame ``F`` stays exactly as it
    was (sources have zero mean, so the paper's ``a u_i`` moves every frame,
    the first of an explosion too); ``a = 0`` then holds the component at its
    value at ``F``. ``anchor`` is left out of the JSON form when ``None``.
    """

    component: int
    factor: float
    frames: tuple | None = None
    fade: float = 0.2
    anchor: int | None = None
    op = "scale"

    def to_dict(self) -> dict:
        d = super().to_dict()
        if d["anchor"] is None:
            del d["anchor"]
        return d

    def apply(self, u, extra, groups, ctx):
        if self.anchor is not None and self.anchor >= u.shape[0]:
            raise EditError(f"scale about frame {self.anchor}: past the end of the {u.shape[0]}-frame clip "
                            f"(frames 0:{u.shape[0]})")
        return super().apply(u, extra, groups, ctx)

    def _change(self, column, weight, w):
        if self.anchor is None:
            return column * (1.0 + (self.factor - 1.0) * w)
        return column + (self.factor - 1.0) * w * (column - column[self.anchor])


@dataclass(frozen=True)
class Translate(_Ranged):
    """``u_i' = u_i + c`` (5.1.3), ``c`` in units of the component's standard deviation."""

    component: int
    amount: float
    frames: tuple | None = None
    fade: float = 0.2
    op = "translate"

    def _change(self, column, weight, w):
        return column + self.amount * weight * w


@dataclass(frozen=True)
class Replace(Edit):
    """``u_i(t1) := u_i(t2)`` (5.1.4): frames ``source`` copied onto frames from ``target``."""

    component: int
    source: tuple
    target: int
    fade: float = 0.2
    op = "replace"

    def apply(self, u, extra, groups, ctx):
        n = u.shape[0]
        s0, s1 = _check_range(self.source, n)
        length, t0 = s1 - s0, int(self.target)
        if not 0 <= t0 <= n - length:
            raise EditError(f"replace copies {length} frames ({s0}:{s1}) to frame {t0}: past the end of the "
                            f"{n}-frame clip (the target must be at most {n - length})")
        w = window(n, (t0, t0 + length), self._fade(ctx))[t0:t0 + length]
        out = u.copy()
        for i, _ in groups.of(self.component):
            out[t0:t0 + length, i] = (1 - w) * u[t0:t0 + length, i] + w * u[s0:s0 + length, i]
        return out, extra, groups


@dataclass(frozen=True)
class Merge(Edit):
    """Show components as one, ``u' = a u_j + b u_k`` (5.1.2, 6.6).

    With all weights 1 the motion does not change; other weights scale the
    members. Later records address the merged component by the number of
    its lowest member.
    """

    components: tuple
    weights: tuple | None = None
    op = "merge"

    def apply(self, u, extra, groups, ctx):
        comps = [int(c) for c in self.components]
        if len(set(comps)) < 2:
            raise EditError("merge needs at least two different components")
        weights = [1.0] * len(comps) if self.weights is None else [float(w) for w in self.weights]
        if len(weights) != len(comps):
            raise EditError(f"merge has {len(comps)} components but {len(weights)} weights")
        u = u.copy()
        merged = []
        for c, a in zip(comps, weights):
            for i, weight in groups.of(c):
                u[:, i] *= a
                merged.append((i, weight * a))
        keep = [g for s, g in enumerate(groups.members) if s not in comps]
        at = min(comps) - sum(1 for s in comps if s < min(comps))
        keep.insert(at, tuple(merged))
        return u, extra, Groups(tuple(keep))


@dataclass(frozen=True)
class CopyAdd(Edit):
    """Add another model's component motion (5.1.5): ``x' = ... + (P A)_2 v_i``.

    The other model's source is stretched in time to this motion's length
    when the frame counts differ.
    """

    model: str
    component: int
    gain: float = 1.0
    frames: tuple | None = None
    fade: float = 0.2
    op = "copy_add"

    def apply(self, u, extra, groups, ctx):
        if ctx.load_model is None:
            raise EditError("copy-and-add needs the other model's file")
        other = ctx.load_model(self.model)
        if other.mixing_.shape[0] != ctx.mixing.shape[0]:
            raise EditError(f"model {self.model} has {other.mixing_.shape[0]} dims, this one {ctx.mixing.shape[0]}")
        if not 0 <= self.component < other.n_components_:
            raise EditError(f"model {self.model} has no component {self.component + 1}")
        v = other.sources_[:, self.component]
        n = u.shape[0]
        v = np.interp(np.linspace(0, v.size - 1, n), np.arange(v.size), v)
        w = window(n, self.frames, self._fade(ctx))
        extra = extra + np.outer(self.gain * w * v, other.mixing_[:, self.component])
        return u, extra, groups


RECORDS = {cls.op: cls for cls in (Scale, Translate, Replace, Merge, CopyAdd)}


def from_dict(d: dict) -> Edit:
    """Rebuild a record from its JSON form."""
    d = dict(d)
    op = d.pop("op", None)
    if op not in RECORDS:
        raise EditError(f"unknown edit operation {op!r}; known: {', '.join(RECORDS)}")
    cls = RECORDS[op]
    names = {f.name for f in fields(cls)}
    unknown = set(d) - names
    if unknown:
        raise EditError(f"edit {op!r} has unknown fields: {', '.join(sorted(unknown))}")
    for key in ("frames", "source", "components", "weights"):
        if d.get(key) is not None:
            d[key] = tuple(d[key])
    try:
        return cls(**d)
    except TypeError as e:
        raise EditError(f"edit {op!r}: {e}") from None
