"""The one workflow every entry point calls.

Load the inputs, prepare and join them, fit the decomposition, replay the
edit records, transfer style, post-process, produce the result:

>>> outcome = run(["walk.bvh", "sneak.bvh"], Settings(transfer=TransferSpec()))  # doctest: +SKIP
>>> save(outcome.result, "sneaky-walk.bvh")                                      # doctest: +SKIP

The command line (``decompose``, ``transfer``, ``edit``, ``apply``,
``analyze``, ``render``), project files and the editor's worker all go
through :func:`decompose` and :func:`produce`, so one set of
:class:`~rtedit.edit.settings.Settings` gives one array wherever it is used.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, replace
from pathlib import Path

from rtedit.decompose import MotionICA
from rtedit.decompose.features import FeatureData, features
from rtedit.decompose.marker_takes import join_takes
from rtedit.decompose.model_file import load_model
from rtedit.decompose.particles import ParticleData, is_particles, join_particles
from rtedit.decompose.prepare import join
from rtedit.edit.operations import EditError
from rtedit.edit.project import Project
from rtedit.edit.result import clip_result
from rtedit.edit.settings import Settings
from rtedit.edit.stack import EditResult, EditStack
from rtedit.edit.style_model import StyleModel, give_style, load_style, project_base
from rtedit.edit.face_emotion import transfer_emotion
from rtedit.edit.particles import transfer_particles
from rtedit.edit.transfer import TransferResult, stylise
from rtedit.errors import MotionError, RteditError
from rtedit.face.regions import with_face_regions, with_stable
from rtedit.io import load
from rtedit.motion import roles
from rtedit.motion.loops import tile
from rtedit.motion.motion import Motion
from rtedit.motion.point_motion import PointMotion


@dataclass(frozen=True, eq=False)
class Fitted:
    """A fitted decomposition and what fitting said.

    Attributes
    ----------
    model : MotionICA
    warnings : tuple of str
        FastICA's recoverable problems (non-convergence and what was done),
        for the caller to show.
    style : StyleModel or None
        For a learned style: ``model`` with its style components.
    """

    model: MotionICA
    warnings: tuple = ()
    style: StyleModel | None = None


@dataclass(frozen=True, eq=False)
class Outcome:
    """Everything one run produced.

    Attributes
    ----------
    model : MotionICA
    edited : EditResult
        Sources and features after the edit records.
    result : Motion or PointMotion
        What is written: the transfer's result, the edited output clip, or
        the output clip unchanged when there is nothing to do.
    transfer : TransferResult or None
    warnings : tuple of str
    """

    model: MotionICA
    edited: EditResult
    result: object
    transfer: TransferResult | None
    warnings: tuple = ()

    def figures(self) -> dict:
        """The transfer's JSON-ready figures, or an empty dict."""
        return {} if self.transfer is None else self.transfer.summary()


def load_inputs(paths, joint_map: dict | None = None) -> list:
    """Every input through the one loader, :func:`rtedit.io.load`.

    Each skeleton is tied to its file name (for messages about joint roles)
    and to ``joint_map`` when given, where the map names that skeleton's
    joints (:func:`rtedit.motion.roles.bind`: a map for one rig leaves the
    other inputs of a cross-rig transfer alone); a map that fits no input
    is refused.
    """
    out = [_with_regions(load(p)) for p in paths]
    _bind_all(out, joint_map, [str(p) for p in paths])
    return out


def bind_joint_map(data: list, settings: Settings) -> None:
    """Tie the settings' joint map to the skeleton of every skeletal input it fits."""
    _bind_all(data or [], dict(settings.joint_map))


def _bind_all(data: list, joint_map: dict | None, sources: list | None = None) -> None:
    skeletal = [(d, None if sources is None else sources[i]) for i, d in enumerate(data) if isinstance(d, Motion)]
    applied = [roles.bind(d.skeleton, joint_map, source=src) for d, src in skeletal]
    if joint_map and applied and not any(applied):
        names = [roles.roles_source(d.skeleton) or f"input {i + 1}" for i, (d, _) in enumerate(skeletal)]
        shown = ", ".join(sorted(set(joint_map.values()))[:3])
        raise roles.RoleError(f"the joint map names no joint of {' or '.join(names)} ({shown}, ...): "
                              "it is for another skeleton")


def _with_regions(data):
    """Marker files name no regions (C3D, TRC): markers named as rtedit's face layout names them take its own."""
    return with_face_regions(data) if isinstance(data, PointMotion) else data


def _with_stable_markers(takes: list, stable: tuple, names: tuple | None) -> list:
    """The takes with the settings' stable markers as their ``stable`` region (as they are with none)."""
    if not stable:
        return takes
    out = []
    for i, take in enumerate(takes):
        try:
            out.append(with_stable(take, "auto" if stable == ("auto",) else list(stable)))
        except RteditError as e:
            raise RteditError(f"{names[i] if names else f'take {i + 1}'}: --stable-markers: {e}") from None
    return out


def _marker_takes(data: list) -> bool:
    return bool(data) and all(isinstance(d, PointMotion) and d.kind == "markers" for d in data)


def features_of(data: list, settings: Settings, names: tuple | None = None) -> FeatureData:
    """Prepare and join skeletal motions or marker takes, or take one particle motion's features.

    Marker takes (faces) join when they hold the same markers; with a
    stable region their head motion is taken off first
    (:func:`rtedit.decompose.marker_takes.join_takes`).

    Particle motions join when their particles correspond (the same count
    and ids: :func:`rtedit.decompose.particles.join_particles`), with the
    settings' attributes decomposed beside the positions.

    Raises
    ------
    RteditError
        For particle motions whose particles do not correspond (the paper's
        registration problem), particles with other data, skeletons with
        point data, marker takes of other markers, attributes for data that
        are not particles.
    """
    dec, prep = settings.decomposition, settings.prepare
    bind_joint_map(data, settings)
    if dec.attributes and not (data and all(is_particles(d) for d in data)):
        raise RteditError(f"--attributes {','.join(dec.attributes)} is for particles: the inputs are not all "
                          "particle motions")
    if prep.stable_markers and not _marker_takes(data):
        raise RteditError("--stable-markers is for marker takes (faces); the inputs are not all markers")
    if _marker_takes(data):
        data = _with_stable_markers(data, prep.stable_markers, names)
        if settings.transfer is not None and settings.transfer.learned:
            raise RteditError("a style learned from a neutral (--style-neutral, --style-model) is for skeletons; "
                              "for faces join the base and the emotion's take (rtedit transfer BASE EMOTION)")
        if any(n > 1 for n in prep.loops):
            raise RteditError("--loop tiles a skeletal cycle; marker takes are joined as they are")
        if settings.decomposition.representation != "points":
            raise RteditError(f"--representation {settings.decomposition.representation} is for skeletons; "
                              "marker takes are points")
        return join_takes(data, names=names, ranges=prep.frames_for(len(data)), resample=prep.resample)
    if settings.transfer is not None and settings.transfer.neutral:
        data, names, prep = _style_inputs(data, names, prep)
    if data and all(isinstance(d, Motion) for d in data):
        data = [_tiled(d, n, names[i] if names else f"input {i + 1}")
                for i, (d, n) in enumerate(zip(data, prep.loops_for(len(data))))]
        return join(data, representation=dec.representation, names=names, ranges=prep.frames_for(len(data)),
                    drop_rest_pose=prep.drop_rest_pose, resample=prep.resample, retarget_to_base=prep.retarget,
                    facing=prep.facing)
    if data and all(is_particles(d) for d in data):
        if any(n > 1 for n in prep.loops):
            raise RteditError("--loop tiles a skeletal cycle; particle motions are joined as they are")
        if dec.representation != "points":
            raise RteditError(f"--representation {dec.representation} is for skeletons; particles are points")
        return join_particles(data, names=names, ranges=prep.frames_for(len(data)), resample=prep.resample,
                              attributes=dec.attributes)
    if len(data) == 1:
        return features(data[0])
    if any(is_particles(d) for d in data):
        raise RteditError("particles join only with particles (of the same simulation's particles)")
    if any(isinstance(d, Motion) for d in data):
        raise RteditError("a skeleton joins only with skeletons, and marker takes only with marker takes")
    raise RteditError("these point motions cannot be joined: join skeletons, or marker takes of the same markers")


def _style_inputs(data: list, names: tuple | None, prep):
    """A style learned from a neutral: the neutral (third input) joined with the style (second), untiled."""
    if len(data) != 3:
        raise EditError(f"a style learned from a neutral needs three inputs (base, style, neutral), not {len(data)}")
    frames = prep.frames_for(3)
    return [data[2], data[1]], names and (names[2], names[1]), replace(prep, frames=(frames[2], frames[1]), loops=())


def _tiled(motion: Motion, cycles: int, name: str) -> Motion:
    try:
        return tile(motion, cycles)
    except MotionError as e:
        raise MotionError(f"{name}: {e}") from None


def decompose(data: list, settings: Settings, names: tuple | None = None) -> Fitted:
    """Prepare, join and fit the decomposition the settings describe.

    Parameters
    ----------
    data : list of Motion or PointMotion
        The inputs, base first.
    names : tuple of str, optional
        One per input (shown in figures and the editor).
    """
    dec, spec = settings.decomposition, settings.transfer
    if spec is not None and spec.style_model is not None:
        style = load_style(spec.style_model)
        return Fitted(style.model, (), style)
    fd = features_of(data, settings, names)
    model = MotionICA(dec.n_components, variance=dec.variance, representation=dec.representation,
                      random_state=dec.seed,
                      independence="spatial" if isinstance(fd, ParticleData) else "temporal")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model.fit(fd)
    style = StyleModel.from_model(model, spec.components) if spec is not None and spec.neutral else None
    return Fitted(model, tuple(str(w.message) for w in caught), style)


def produce(model: MotionICA, records, settings: Settings, data: list | None = None, *,
            load_model=None, fitted_warnings: tuple = (), style: StyleModel | None = None) -> Outcome:
    """Replay the edit records, transfer style and post-process.

    Parameters
    ----------
    model : MotionICA
        Fitted (by :func:`decompose`, or projected into another model).
    records : sequence of Edit
    data : list, optional
        The inputs as loaded: with no records and no transfer, the output
        clip is returned as it was read instead of a reconstruction.
    load_model : callable, optional
        Reads another model file (for copy-and-add records).
    style : StyleModel, optional
        For a learned style, :attr:`Fitted.style`; default made from
        ``model`` (or read from the settings' style file). The base, the
        first of ``data``, is projected into it; edit records act on the
        projected base.
    """
    records = list(records)
    bind_joint_map(data, settings)
    if settings.transfer is not None and settings.transfer.learned:
        if style is None:
            spec = settings.transfer
            style = load_style(spec.style_model) if spec.style_model else StyleModel.from_model(model, spec.components)
        prep = settings.prepare
        base = _tiled(data[0], prep.loops_for(1)[0], "the base")
        projected = project_base(style, base, facing=prep.facing, drop_rest_pose=prep.drop_rest_pose,
                                 frames=prep.frames_for(1)[0])
        edited = EditStack(records).replay(projected.model, pure=settings.pure, load_model=load_model)
        tr = give_style(style, projected, settings.transfer, edited, post=settings.post, pure=settings.pure)
        return Outcome(projected.model, edited, tr.motion, tr, fitted_warnings)
    edited = EditStack(records).replay(model, pure=settings.pure, load_model=load_model)
    takes = getattr(model.data_, "takes", ())
    if settings.transfer is not None:
        if isinstance(model.data_, ParticleData):
            tr = transfer_particles(model, settings.transfer, edited, pure=settings.pure)
        elif takes:
            tr = transfer_emotion(model, settings.transfer, edited, pure=settings.pure)
        else:
            tr = stylise(model, settings.transfer, edited, post=settings.post, pure=settings.pure)
        return Outcome(model, edited, tr.motion, tr, fitted_warnings)
    clip = settings.output_clip
    if not 0 <= clip < len(model.data_.frame_ranges):
        raise EditError(f"output clip {clip + 1} does not exist (the model joins {len(model.data_.frame_ranges)})")
    if not records and data is not None and isinstance(data[clip], Motion):
        clips = model.data_.clips  # the input as prepared from: tiled when the settings loop it
        original = clips[clip].original if clips and clip < len(clips) else data[clip]
        return Outcome(model, edited, original, None, fitted_warnings)
    if not records and clip < len(takes):
        return Outcome(model, edited, takes[clip].original, None, fitted_warnings)  # the take as read, gaps and all
    result = clip_result(model, edited.x, clip, settings.post)
    if clip < len(takes):
        result = takes[clip].restore(result)  # the take's own head motion back
    return Outcome(model, edited, result, None, fitted_warnings)


def run(inputs, settings: Settings, records=(), *, names: tuple | None = None) -> Outcome:
    """The whole workflow on paths or loaded motions.

    Parameters
    ----------
    inputs : list of path or of Motion / PointMotion
    records : sequence of Edit
    names : tuple of str, optional
        Default the file names.
    """
    inputs = list(inputs)
    paths = [i for i in inputs if isinstance(i, (str, os.PathLike))]
    data = load_inputs(inputs, dict(settings.joint_map)) if len(paths) == len(inputs) else inputs
    if names is None and paths:
        names = tuple(Path(p).name for p in paths)
    fitted = decompose(data, settings, names)
    return produce(fitted.model, records, settings, data, load_model=load_model, fitted_warnings=fitted.warnings,
                   style=fitted.style)


def run_project(project: Project) -> Outcome:
    """Replay a project file's inputs, settings and records."""
    return run(project.inputs, project.settings, project.edits.records)
