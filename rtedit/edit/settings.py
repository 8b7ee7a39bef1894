"""Every setting that decides a result, in one object that round-trips through JSON.

:class:`Settings` is what a project file, the editor's recovery file and
every command-line entry point share: preparation switches, the
decomposition, the transfer (with lambda), post-processing, playback and the
names a user gave components. Edit records are not settings; they are kept
beside them (:mod:`rtedit.edit.stack`).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields, replace

from rtedit.edit.operations import MAX_FADE
from rtedit.edit.postprocess import PostOptions
from rtedit.edit.transfer import TransferSpec
from rtedit.errors import RteditError
from rtedit.motion.representations import REPRESENTATIONS
from rtedit.motion.roles import RoleError, check_joint_map

FACINGS = ("auto", "clip", "frame", "none")


class SettingsError(RteditError):
    """A settings value is missing, of the wrong type or out of range.

    Attributes
    ----------
    key : tuple of str and int
        Where in the settings' JSON form the value is (``("prepare",
        "frames", 0)``); for an unknown setting, that setting's own name is
        last. A project file turns it into a line and column.
    """

    def __init__(self, message: str, key: tuple = ()):
        super().__init__(message)
        self.key = tuple(key)


@dataclass(frozen=True)
class Preparation:
    """How clips are prepared before they are joined (the paper's 6.2-6.3).

    Attributes
    ----------
    facing : {"auto", "clip", "frame", "none"}
    drop_rest_pose : bool
        Leave out a leading reference pose (CMU clips start with one).
    resample : bool
        Resample the other clips to the base clip's frame rate.
    retarget : bool
        Put the other clips on the base skeleton.
    frames : tuple of ((start, stop) or None)
        A frame range per input (half-open, the file's numbering); an
        empty tuple or ``None`` entries use whole clips.
    loops : tuple of int
        Cycles to tile each input to (a looped clip, :func:`rtedit.motion.loops.tile`);
        missing entries are 1 (the clip as it is).
    stable_markers : tuple of str
        Marker takes: the markers that move only with the head, whose rigid
        motion is taken off before they are joined (``--stable-markers``):
        marker names, or ``("auto",)`` for the least-moving markers; empty
        keeps each take's own stable region (rtedit's face layout has one).
    """

    facing: str = "auto"
    drop_rest_pose: bool = True
    resample: bool = True
    retarget: bool = True
    frames: tuple = ()
    loops: tuple = ()
    stable_markers: tuple = ()

    def frames_for(self, n_inputs: int) -> list:
        """One range or ``None`` per input."""
        got = list(self.frames) + [None] * (n_inputs - len(self.frames))
        return got[:n_inputs]

    def loops_for(self, n_inputs: int) -> list:
        """Cycles per input."""
        return (list(self.loops) + [1] * n_inputs)[:n_inputs]


@dataclass(frozen=True)
class Decomposition:
    """How many components, in which representation, from which seed.

    Attributes
    ----------
    n_components : int or None
        ``None`` chooses it from ``variance``.
    variance : float
        Share of the variance the components hold when ``n_components`` is
        ``None``.
    representation : str
        One of :data:`rtedit.motion.representations.REPRESENTATIONS`.
    seed : int
        FastICA's random state.
    attributes : tuple of str
        Particles: per-particle attributes (``temperature``) decomposed with
        the positions (:mod:`rtedit.decompose.particles`). Left out of the
        JSON form when empty.
    """

    n_components: int | None = 5
    variance: float = 0.95
    representation: str = "points"
    seed: int = 0
    attributes: tuple = ()


@dataclass(frozen=True)
class Playback:
    """How the result plays (the editor and video renders).

    Attributes
    ----------
    speed : float
        Playback rate (1 is real time).
    loop : (start, stop) or None
        Frames that play in a loop; default the whole result.
    """

    speed: float = 1.0
    loop: tuple | None = None


@dataclass(frozen=True)
class Settings:
    """Everything besides the inputs and edit records that decides a result.

    Attributes
    ----------
    prepare : Preparation
    decomposition : Decomposition
    transfer : TransferSpec or None
        Style transfer from the second input onto the first (with lambda
        as ``transfer.amount``); ``None`` for edits alone.
    post : PostOptions
        Post-processing of every skeletal result (6.9).
    pure : bool
        The paper's pure reconstruction instead of keeping the PCA residual.
    output_clip : int
        Which joined input an edit (without transfer) writes.
    playback : Playback
    component_names : tuple of (int, str)
        Names given by the user, by 0-based component.
    joint_map : tuple of (str, str)
        The user's joint map, (role, joint name) pairs sorted by role
        (``--joint-map``): overrides the joint roles found by name and
        topology (:mod:`rtedit.motion.roles`). JSON: an object.
    """

    prepare: Preparation = field(default_factory=Preparation)
    decomposition: Decomposition = field(default_factory=Decomposition)
    transfer: TransferSpec | None = None
    post: PostOptions = field(default_factory=PostOptions)
    pure: bool = False
    output_clip: int = 0
    playback: Playback = field(default_factory=Playback)
    component_names: tuple = ()
    joint_map: tuple = ()

    def to_dict(self) -> dict:
        """JSON-ready (ranges as lists, component names keyed by 0-based number)."""
        d = asdict(self)
        d["prepare"]["frames"] = [None if r is None else list(r) for r in self.prepare.frames]
        d["transfer"] = None if self.transfer is None else self.transfer.to_dict()
        d["playback"]["loop"] = None if self.playback.loop is None else list(self.playback.loop)
        d["component_names"] = {str(i): name for i, name in self.component_names}
        d["joint_map"] = dict(self.joint_map)
        if self.decomposition.attributes:
            d["decomposition"]["attributes"] = list(self.decomposition.attributes)
        else:
            del d["decomposition"]["attributes"]
        return d

    @classmethod
    def from_dict(cls, d) -> "Settings":
        """The inverse of :meth:`to_dict`; missing keys take their defaults.

        Raises
        ------
        SettingsError
            Naming the key, for an unknown key, a value of the wrong type or
            one out of range.
        """
        d = dict(_mapping(d, ()))
        parts = {}
        for key, kind in (("prepare", Preparation), ("decomposition", Decomposition), ("post", PostOptions),
                          ("playback", Playback)):
            parts[key] = _dataclass_from(kind, d.pop(key, {}), (key,))
        prep = parts["prepare"]
        parts["prepare"] = replace(prep, frames=tuple(
            _range(r, ("prepare", "frames", i), optional=True)
            for i, r in enumerate(_list(prep.frames, ("prepare", "frames")))),
            loops=tuple(_list(prep.loops, ("prepare", "loops"))),
            stable_markers=tuple(_list(prep.stable_markers, ("prepare", "stable_markers"))))
        attributes = _list(parts["decomposition"].attributes, ("decomposition", "attributes"))
        parts["decomposition"] = replace(parts["decomposition"], attributes=tuple(attributes))
        loop = parts["playback"].loop
        parts["playback"] = replace(parts["playback"], loop=_range(loop, ("playback", "loop"), optional=True))
        transfer = d.pop("transfer", None)
        if transfer is not None:
            transfer = _transfer(transfer)
        names = _mapping(d.pop("component_names", {}), ("component_names",))
        for i, n in names.items():
            if not (i.isascii() and i.isdigit() and len(i) < 10):
                raise SettingsError(f"component_names: keys must be component numbers (from 0), not {i[:40]!r}",
                                    ("component_names", i))
            if not isinstance(n, str):
                raise SettingsError(f"component_names.{i} must be str, not {n!r}", ("component_names", i))
        names = tuple(sorted((int(i), n) for i, n in names.items()))
        joint_map = _mapping(d.pop("joint_map", {}), ("joint_map",))
        try:
            joint_map = tuple(sorted(check_joint_map(joint_map, "joint_map").items()))
        except RoleError as e:
            raise SettingsError(str(e), ("joint_map",)) from None
        scalars = _dataclass_from(cls, d, (), allowed={"pure", "output_clip"})
        out = cls(transfer=transfer, component_names=names, pure=scalars.pure, output_clip=scalars.output_clip,
                  joint_map=joint_map, **parts)
        out.check()
        return out

    def check(self) -> None:
        """Raise :class:`SettingsError` for a value out of range."""
        prep, dec, post, play = self.prepare, self.decomposition, self.post, self.playback
        for i, n in enumerate(prep.loops):
            if not (isinstance(n, int) and not isinstance(n, bool) and 1 <= n <= MAX_LOOPS):
                raise SettingsError(f"prepare.loops[{i}] must be a whole number of cycles from 1 to {MAX_LOOPS}, "
                                    f"not {n!r}", ("prepare", "loops", i))
        for i, name in enumerate(prep.stable_markers):
            if not (isinstance(name, str) and name.strip()) or (name == "auto" and len(prep.stable_markers) > 1):
                raise SettingsError(f"prepare.stable_markers[{i}] must be a marker's name (or the list just "
                                    f"[\"auto\"]), not {_shown(name)}", ("prepare", "stable_markers", i))
        if prep.facing not in FACINGS:
            raise SettingsError(f"prepare.facing must be one of {', '.join(FACINGS)}, not {prep.facing!r}",
                                ("prepare", "facing"))
        if dec.n_components is not None and (not isinstance(dec.n_components, int) or dec.n_components < 1):
            raise SettingsError(f"decomposition.n_components must be a whole number >= 1, not {dec.n_components!r}",
                                ("decomposition", "n_components"))
        if not (isinstance(dec.variance, (int, float)) and 0 < dec.variance <= 1):
            raise SettingsError(f"decomposition.variance must be in (0, 1], not {dec.variance!r}",
                                ("decomposition", "variance"))
        if dec.representation not in REPRESENTATIONS:
            raise SettingsError(f"decomposition.representation must be one of {', '.join(REPRESENTATIONS)}, "
                                f"not {dec.representation!r}", ("decomposition", "representation"))
        if not (isinstance(dec.seed, int) and not isinstance(dec.seed, bool) and 0 <= dec.seed < 2 ** 32):
            raise SettingsError(f"decomposition.seed must be a whole number 0 .. 2**32 - 1, not {dec.seed!r}",
                                ("decomposition", "seed"))
        for i, a in enumerate(dec.attributes):
            if not (isinstance(a, str) and a) or a in dec.attributes[:i]:
                raise SettingsError(f"decomposition.attributes[{i}] must be an attribute's name, given once, "
                                    f"not {_shown(a)}", ("decomposition", "attributes", i))
        if not (_finite(post.cutoff) and post.cutoff > 0):
            raise SettingsError(f"post.cutoff must be a positive number of Hz, not {post.cutoff!r}", ("post", "cutoff"))
        if not (_finite(play.speed) and play.speed > 0):
            raise SettingsError(f"playback.speed must be positive, not {play.speed!r}", ("playback", "speed"))
        if self.transfer is not None:
            _check_transfer(self.transfer)
        if not isinstance(self.output_clip, int) or self.output_clip < 0:
            raise SettingsError(f"output_clip must be a whole number >= 0, not {self.output_clip!r}", ("output_clip",))


def with_joint_map(settings: Settings, joint_map: dict | None) -> Settings:
    """``settings`` carrying a joint map (``{role: joint name}``, checked)."""
    return replace(settings, joint_map=tuple(sorted(check_joint_map(dict(joint_map or {})).items())))


def named(settings: Settings, component: int, name: str) -> Settings:
    """``settings`` with a 0-based component named ``name`` (an empty name removes it)."""
    names = dict(settings.component_names)
    names.pop(component, None)
    if name.strip():
        names[component] = name.strip()
    return replace(settings, component_names=tuple(sorted(names.items())))


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _name(key: tuple) -> str:
    """``("prepare", "frames", 0)`` -> ``prepare.frames[0]`` (the root is ``settings``)."""
    out = ""
    for k in key:
        out += f"[{k}]" if isinstance(k, int) else (f".{k}" if out else str(k))
    return out or "settings"


def _shown(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _mapping(value, key: tuple) -> dict:
    if not isinstance(value, dict):
        raise SettingsError(f"{_name(key)} must be an object, not {type(value).__name__}", key)
    return value


def _list(value, key: tuple) -> list:
    if value is None:
        return []
    if not isinstance(value, (list, tuple)):
        raise SettingsError(f"{_name(key)} must be a list, not {type(value).__name__}", key)
    return list(value)


def _range(value, key: tuple, *, optional: bool):
    if value is None and optional:
        return None
    if (not isinstance(value, (list, tuple)) or len(value) != 2
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)):
        raise SettingsError(f"{_name(key)} must be [start, stop] in whole frames, not {_shown(value)}", key)
    if not 0 <= value[0] < value[1]:
        raise SettingsError(f"{_name(key)} must have 0 <= start < stop, not {list(value)}", key)
    return tuple(value)


_TYPES = {bool: (bool,), int: (int,), float: (int, float), str: (str,)}


def _dataclass_from(kind, d, key: tuple, allowed: set | None = None):
    """``kind(**d)`` with each key known and each scalar of its field's type."""
    d = _mapping(d, key)
    known = {f.name: f for f in fields(kind)}
    names = set(known) if allowed is None else allowed
    unknown = sorted(set(d) - names)
    if unknown:
        raise SettingsError(f"{_name(key)}: unknown setting {unknown[0]!r} (known: {', '.join(sorted(names))})",
                            key + (unknown[0],))
    for k, value in d.items():
        want = _TYPES.get(_field_type(known[k]))
        if want and value is not None and (not isinstance(value, want) or (bool not in want and isinstance(value, bool))):
            raise SettingsError(f"{_name(key + (k,))} must be {want[-1].__name__}, not {_shown(value)}", key + (k,))
    return kind(**{k: v for k, v in d.items() if k in names})


def _transfer(value) -> TransferSpec:
    """A :class:`TransferSpec` from its JSON form, each field's type checked."""
    d = dict(_mapping(value, ("transfer",)))
    known = {f.name for f in fields(TransferSpec)}
    unknown = sorted(set(d) - known)
    if unknown:
        raise SettingsError(f"transfer: unknown setting {unknown[0]!r} (known: {', '.join(sorted(known))})",
                            ("transfer", unknown[0]))
    components = d.get("components", "auto")
    if components != "auto" and not (isinstance(components, (list, tuple)) and all(
            isinstance(c, int) and not isinstance(c, bool) and c >= 0 for c in components)):
        raise SettingsError(f"transfer.components must be 'auto' or a list of component numbers (from 0), "
                            f"not {_shown(components)}", ("transfer", "components"))
    for k, kinds, what in (("align_dof", (str,), "str"), ("timing", (str,), "str"), ("amount", (int, float), "float"),
                           ("fade", (int, float), "float"), ("band", (int,), "int or null"),
                           ("style_model", (str,), "str or null")):
        v = d.get(k)
        if v is not None and (not isinstance(v, kinds) or isinstance(v, bool)):
            raise SettingsError(f"transfer.{k} must be {what}, not {_shown(v)}", ("transfer", k))
    if "neutral" in d and not isinstance(d["neutral"], bool):
        raise SettingsError(f"transfer.neutral must be true or false, not {_shown(d['neutral'])}",
                            ("transfer", "neutral"))
    if d.get("frames") is not None:
        d["frames"] = _range(d["frames"], ("transfer", "frames"), optional=False)
    return TransferSpec.from_dict(d)


MAX_LOOPS = 1000      # cycles a looped clip is tiled to
AMOUNT_LIMIT = 10.0   # |lambda|: past ten times the style difference no body takes the pose
MAX_BAND = 10 ** 6    # DTW half-width in frames: wider than any clip, and the DTW's C code takes no more


def _check_transfer(t: TransferSpec) -> None:
    if not (_finite(t.amount) and abs(t.amount) <= AMOUNT_LIMIT):
        raise SettingsError(f"transfer.amount must be a finite number from {-AMOUNT_LIMIT:g} to {AMOUNT_LIMIT:g}, "
                            f"not {t.amount!r}", ("transfer", "amount"))
    if t.timing not in ("base", "style"):
        raise SettingsError(f"transfer.timing must be 'base' or 'style', not {_shown(t.timing)}",
                            ("transfer", "timing"))
    if not (_finite(t.fade) and 0 <= t.fade <= MAX_FADE):
        raise SettingsError(f"transfer.fade must be 0 to {MAX_FADE:g} seconds, not {t.fade!r}", ("transfer", "fade"))
    if t.neutral and t.style_model is not None:
        raise SettingsError("transfer.neutral and transfer.style_model exclude each other: a style is learned from "
                            "a neutral or read from a file", ("transfer", "style_model"))
    if t.learned and t.timing != "base":
        raise SettingsError("transfer.timing must be 'base' for a learned style (its style clip may be of another "
                            "content)", ("transfer", "timing"))
    if t.style_model is not None and not t.style_model:
        raise SettingsError("transfer.style_model must name a file or be null", ("transfer", "style_model"))
    if t.band is not None and not (isinstance(t.band, int) and 1 <= t.band <= MAX_BAND):
        raise SettingsError(f"transfer.band must be a whole number of frames from 1 to {MAX_BAND} or null, "
                            f"not {t.band!r}", ("transfer", "band"))


def _field_type(f):
    t = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", "")
    return {"bool": bool, "int": int, "float": float, "str": str}.get(t.split(" |")[0].strip())
