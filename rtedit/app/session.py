"""The editor's state and commands, without any GUI (testable on its own).

One :class:`Session` holds a history of :class:`EditState` values (the open
inputs, every setting, live component weights and offsets, edit records):
undo and redo move through it, so opening a file, re-decomposing and
swapping A and B are undone like any edit. Results come from
:mod:`rtedit.pipeline` on a worker thread; the old result stays usable until
the new one is ready, and models already fitted for a state are kept, so
undoing a re-decomposition is instant. Every load or computation error is
kept in :attr:`errors` and never closes or changes the open project.
"""

from __future__ import annotations

import os
import time
import traceback
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from rtedit import pipeline
from rtedit.edit.operations import Edit, Scale, Translate
from rtedit.edit.settings import Decomposition, Settings, with_joint_map
from rtedit.edit.stack import EditStack
from rtedit.edit.transfer import TransferSpec
from rtedit.errors import RteditError

MODELS_KEPT = 8  # fitted models kept for undo and redo


def state_folder() -> Path:
    """``$XDG_STATE_HOME/rtedit`` (default ``~/.local/state/rtedit``), created."""
    base = os.environ.get("XDG_STATE_HOME") or os.path.join(os.path.expanduser("~"), ".local", "state")
    folder = Path(base) / "rtedit"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


@dataclass(frozen=True, eq=False)
class Input:
    """One open motion (compared by identity).

    Attributes
    ----------
    path : str or None
        Its file (``None`` for the built-in motions).
    name : str
    data : Motion or PointMotion
    """

    path: str | None
    name: str
    data: object


@dataclass(frozen=True)
class EditState:
    """Everything undo restores.

    Attributes
    ----------
    inputs : tuple of Input
        The open motions, base (A) first.
    settings : Settings
        Every setting (preparation, decomposition, transfer with lambda,
        post-processing, playback, component names).
    weights, offsets : tuple of float
        Live scale and translation of each component (``c = w u + o``);
        empty until a model gives the count.
    records : tuple of Edit
        Further operations (replace, merge, ranged edits, copy-and-add).
    model : MotionICA or None
        A model given instead of fitted (a motion projected into another
        model, 5.1.5).
    """

    inputs: tuple = ()
    settings: Settings = Settings()
    weights: tuple = ()
    offsets: tuple = ()
    records: tuple = ()
    model: object = None

    @property
    def transfer(self) -> TransferSpec | None:
        return self.settings.transfer

    @property
    def amount(self) -> float:
        """Lambda of the interpolation continuum (1 without a transfer)."""
        return 1.0 if self.settings.transfer is None else self.settings.transfer.amount

    def with_amount(self, amount: float) -> "EditState":
        if self.settings.transfer is None:
            return self
        return replace(self, settings=replace(self.settings, transfer=replace(self.settings.transfer,
                                                                              amount=float(amount))))

    def with_settings(self, **changes) -> "EditState":
        return replace(self, settings=replace(self.settings, **changes))

    def decomposition_key(self) -> tuple:
        """What decides the model: the inputs, their preparation and the decomposition."""
        return (tuple(id(i) for i in self.inputs), self.settings.prepare, self.settings.decomposition,
                id(self.model))

    @property
    def scale_anchor(self) -> int | None:
        """The frame the live scales are about: the first for particles (an explosion keeps its start), else none."""
        from rtedit.decompose.particles import is_particles
        return 0 if self.inputs and is_particles(self.inputs[0].data) else None

    def edit_records(self) -> list[Edit]:
        """The weights and offsets as records, then the other records (what a project saves)."""
        out: list[Edit] = []
        anchor = self.scale_anchor
        for i, w in enumerate(self.weights):
            if w != 1.0:
                out.append(Scale(i, float(w), anchor=anchor))
        for i, c in enumerate(self.offsets):
            if c != 0.0:
                out.append(Translate(i, float(c)))
        return out + list(self.records)

    def sized(self, k: int) -> "EditState":
        """Weights and offsets for ``k`` components (new ones neutral)."""
        if len(self.weights) == k and len(self.offsets) == k:
            return self
        w = (tuple(self.weights) + (1.0,) * k)[:k]
        o = (tuple(self.offsets) + (0.0,) * k)[:k]
        return replace(self, weights=w, offsets=o)


@dataclass
class Results:
    """What the views draw, made on the worker thread and swapped in whole."""

    model: object = None
    transfer: object = None        # TransferResult
    processed: object = None       # Motion: exactly what Export writes
    processed_for: EditState | None = None
    scores: np.ndarray | None = None
    key: tuple | None = None       # the decomposition key the model belongs to
    analysis: list | None = None   # the paper's 4.3 figures per component (rtedit analyze's table)


class Session:
    """The open project of the editor."""

    def __init__(self, *, autosave: bool = True):
        self.state = EditState()
        self.undo_stack: list[EditState] = []
        self.redo_stack: list[EditState] = []
        self.results = Results()
        self.errors: list[str] = []
        self.messages: list[str] = []
        self.autosave = autosave
        self.face_mesh = (None, None)  # (MESH.obj, MAP.json) marker models are drawn on (rtedit view --mesh)
        self._height_of = (None, None)  # a particle model and its plume-height component (first_selection)
        self.version = 0            # bumps when results change: views rebuild
        self.busy = ""              # what the worker is doing, for a progress indicator
        self._models: dict = {}     # decomposition key -> (model, scores)
        self._saved = _content(self.state)  # what a save, a load or an open left: nothing unsaved
        # Work an earlier run left, moved aside before this session's autosave can overwrite it.
        self.recovery_offer, self.recovery_reason = take_recovery() if autosave else (None, "")
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="rtedit-worker")
        self._jobs: list = []

    # ----- what is open ----------------------------------------------------------------------
    @property
    def paths(self) -> list[str]:
        """Files of the open motions (empty when any of them has none)."""
        paths = [i.path for i in self.state.inputs]
        return paths if all(paths) else []

    @property
    def motions(self) -> list:
        return [i.data for i in self.state.inputs]

    @property
    def names(self) -> list[str]:
        return [i.name for i in self.state.inputs]

    @property
    def settings(self) -> Settings:
        return self.state.settings

    # ----- loading -------------------------------------------------------------------------
    def open_files(self, paths: list[str], settings: Settings | None = None) -> bool:
        """Load files through the one loader and decompose them (an undoable step).

        The settings' joint map (``--joint-map``) decides the skeletons' roles.
        On any error the open project stays as it was.
        """
        joint_map = dict(settings.joint_map) if settings else {}
        loaded = []
        for p in paths:
            try:
                loaded.append(pipeline.load_inputs([p], joint_map)[0])
            except RteditError as e:
                self.report(str(e))
                return False
            except Exception as e:  # a reader bug must not close the editor
                self.report(f"{p}: could not be read ({type(e).__name__}: {e})")
                return False
        inputs = tuple(Input(str(Path(p).resolve()), Path(p).stem, m) for p, m in zip(paths, loaded))
        self._open(inputs, settings)
        return True

    def open(self, paths: list[str], joint_map: dict | None = None) -> bool:
        """What the editor opens from a path list: one ``.json`` is a project, anything else motion files.

        ``joint_map`` (role to joint name) applies to motion files; a project keeps its own.
        """
        if len(paths) == 1 and paths[0].lower().endswith(".json"):
            return self.load_project(paths[0])
        if joint_map:
            return self.open_files(paths, with_joint_map(self._new_settings(), joint_map))
        return self.open_files(paths)

    def open_motions(self, motions: list, names: list[str], settings: Settings | None = None) -> None:
        """Open in-memory motions (the built-in demo); they have no files until saved."""
        self._open(tuple(Input(None, n, m) for m, n in zip(motions, names)), settings)

    def _open(self, inputs: tuple, settings: Settings | None) -> None:
        if settings is None:
            settings = self._new_settings()
        self.apply(EditState(inputs=inputs, settings=settings))
        self._saved = _content(self.state)

    def _new_settings(self) -> Settings:
        """A new clip keeps the decomposition and post-processing settings, not the old clip's edits."""
        return Settings(decomposition=self.settings.decomposition, post=self.settings.post)

    def swap_inputs(self) -> None:
        """Turn the transfer's direction: B becomes the base and A the style (undoable).

        The clips are prepared relative to the base, so they are joined and
        decomposed again (in the background); a transfer is kept with its
        settings, its components re-picked automatically (the new
        decomposition numbers them anew) and its frame range dropped (it
        counted frames of the old base).
        """
        st = self.state
        if len(st.inputs) != 2:
            raise RteditError("swapping A and B needs two open motions")
        transfer = st.transfer and replace(st.transfer, components="auto", frames=None)
        prep = replace(st.settings.prepare, frames=tuple(reversed(st.settings.prepare.frames_for(2))))
        self.apply(EditState(inputs=st.inputs[::-1], settings=replace(st.settings, transfer=transfer, prepare=prep,
                                                                      component_names=())))

    def report(self, message: str) -> None:
        self.errors.append(message)

    # ----- background work -----------------------------------------------------------------
    def _submit(self, what: str, fn, done) -> None:
        self.busy = what

        def run():
            try:
                return fn()
            except RteditError as e:
                return e
            except Exception as e:
                return RuntimeError(f"{what} failed: {type(e).__name__}: {e}\n{traceback.format_exc(limit=3)}")

        self._jobs.append((self._pool.submit(run), done, what))

    def poll(self) -> bool:
        """Take finished background results (call once per frame on the GUI thread)."""
        changed = False
        for job in list(self._jobs):
            fut, done, what = job
            if fut.done():
                self._jobs.remove(job)
                result = fut.result()
                if isinstance(result, Exception):
                    self.report(str(result).split("\n")[0])
                else:
                    done(result)
                    changed = True
        self.busy = self._jobs[0][2] if self._jobs else ""
        return changed

    def wait(self, timeout: float = 30.0) -> None:
        """Block until background work is done (tests, headless rendering)."""
        end = time.time() + timeout
        while self._jobs and time.time() < end:
            time.sleep(0.01)
            self.poll()
        self.poll()

    @property
    def working(self) -> bool:
        return bool(self._jobs)

    # ----- decomposition -------------------------------------------------------------------
    def redecompose(self, decomposition: Decomposition) -> None:
        """Decompose again with other settings (an undoable step; edits start afresh)."""
        st = self.state
        transfer = st.transfer and replace(st.transfer, components="auto")
        self.apply(replace(st, settings=replace(st.settings, decomposition=decomposition, transfer=transfer,
                                                component_names=()),
                           weights=(), offsets=(), records=()))

    def _sync(self) -> None:
        """Bring the results to the current state: a model for its key, then the processed result."""
        key = self.state.decomposition_key()
        if self.results.key == key:
            self.state = self.state.sized(self.results.model.n_components_)
            self.refresh()
            return
        if self.state.model is not None:
            self._use_model(key, self.state.model, None)
            return
        if key in self._models:
            self._use_model(key, *self._models[key])
            return
        if not self.state.inputs:
            return
        data, names, settings = self.motions, tuple(self.names), self.settings

        def work():
            from rtedit.decompose.style_scores import style_scores
            fitted = pipeline.decompose(data, settings, names)
            fd = fitted.model.data_
            scores = style_scores(fitted.model.sources_, fd.frame_ranges) if len(fd.frame_ranges) > 1 else None
            return fitted, scores

        def done(result):
            fitted, scores = result
            for w in fitted.warnings:
                self.messages.append(f"warning: {w}")
            self._models[key] = (fitted.model, scores)
            while len(self._models) > MODELS_KEPT:
                self._models.pop(next(iter(self._models)))
            if self.state.decomposition_key() == key:
                self._use_model(key, fitted.model, scores)

        self._submit("decomposing", work, done)

    def _use_model(self, key, model, scores) -> None:
        self.results = Results(model=model, scores=scores, key=key)
        self.state = self.state.sized(model.n_components_)
        self.version += 1
        self.refresh()
        self._analyse(model)

    def _analyse(self, model) -> None:
        """The per-component figures of ``rtedit analyze`` for the Analysis panel, on the worker."""
        from rtedit.analysis.metrics import component_table

        def done(table):
            if self.results.model is model:
                self.results = replace(self.results, analysis=table)

        self._submit("analysing", lambda: component_table(model), done)

    # ----- edits with undo -----------------------------------------------------------------
    def apply(self, new_state: EditState, *, record_undo: bool = True) -> None:
        """Make ``new_state`` current; results follow in the background."""
        if new_state == self.state:
            return
        if record_undo:
            self.undo_stack.append(self.state)
            self.redo_stack.clear()
        self.state = new_state
        self._sync()
        self._autosave()

    def commit(self, before: EditState) -> None:
        """A slider was released: ``before`` becomes one undo step."""
        if before != self.state:
            self.undo_stack.append(before)
            self.redo_stack.clear()
            self.refresh()
            self._autosave()

    def undo(self) -> bool:
        if not self.undo_stack:
            return False
        self.redo_stack.append(self.state)
        self.state = self.undo_stack.pop()
        self._sync()
        self._autosave()
        return True

    def redo(self) -> bool:
        if not self.redo_stack:
            return False
        self.undo_stack.append(self.state)
        self.state = self.redo_stack.pop()
        self._sync()
        self._autosave()
        return True

    def set_weight(self, i: int, value: float) -> None:
        w = list(self.state.weights)
        w[i] = float(value)
        self.apply(replace(self.state, weights=tuple(w)))

    def push_record(self, record: Edit) -> None:
        self.apply(replace(self.state, records=self.state.records + (record,)))

    def set_transfer(self, spec: TransferSpec | None) -> None:
        self.apply(self.state.with_settings(transfer=spec))

    def set_settings(self, settings: Settings, *, record_undo: bool = True) -> None:
        """Change settings that keep the model (post-processing, playback, names)."""
        self.apply(replace(self.state, settings=settings), record_undo=record_undo)

    def first_selection(self) -> int | None:
        """The component selected when inputs open: the suggested style, or for particles the plume's height."""
        suggested = self.suggested_components()
        if suggested:
            return suggested[0]
        model = self.results.model
        from rtedit.decompose.particles import ParticleData
        if model is None or not isinstance(model.data_, ParticleData):
            return None
        if self._height_of[0] is not model:
            from rtedit.analysis.plume import component_features
            self._height_of = (model, component_features(model)["best"]["height"]["component"] - 1)
        return self._height_of[1]

    def suggested_components(self) -> tuple:
        from rtedit.decompose.style_scores import auto_components
        if self.results.scores is None:
            return ()
        return auto_components(self.results.scores)

    # ----- results -------------------------------------------------------------------------
    def edited(self, state: EditState | None = None):
        """The EditResult of a state (cheap: sources only, done on the calling thread)."""
        from rtedit.decompose.model_file import load_model
        state = state or self.state
        return EditStack(state.edit_records()).replay(self.results.model, pure=state.settings.pure,
                                                      load_model=load_model)

    def refresh(self) -> None:
        """Recompute the post-processed result (export-equal) for the current state, in the background."""
        model = self.results.model
        if model is None:
            return
        state = self.state
        settings = state.settings
        if settings.transfer is not None and len(model.data_.frame_ranges) < 2:
            settings = replace(settings, transfer=None)

        def work():
            from rtedit.decompose.model_file import load_model
            return state, pipeline.produce(model, state.edit_records(), settings, [i.data for i in state.inputs],
                                           load_model=load_model)

        def done(result):
            st, outcome = result
            if st == self.state:
                self.results = replace(self.results, transfer=outcome.transfer, processed=outcome.result,
                                       processed_for=st)
                self.version += 1

        self._submit("post-processing", work, done)

    @property
    def processed_is_current(self) -> bool:
        return self.results.processed is not None and self.results.processed_for == self.state

    def project_file(self, path: str) -> bool:
        """Project a motion that was not in the training set into the current model (5.1.5).

        The projected motion becomes the edited motion (undoable); an error keeps the project.
        """
        from rtedit.decompose.project_into import project_into
        if self.results.model is None:
            self.report("decompose a motion first: projection needs a model")
            return False
        try:
            motion = pipeline.load_inputs([path])[0]
            model = project_into(self.results.model, motion)
        except RteditError as e:
            self.report(str(e))
            return False
        # No file of its own: a projection is exported, not saved as a project of its inputs.
        self.apply(EditState(inputs=(Input(None, Path(path).stem, motion),),
                             settings=replace(self.settings, transfer=None, component_names=()), model=model))
        self.messages.append(f"{path} projected into the model; export the result to keep it")
        return True

    # ----- projects --------------------------------------------------------------------------
    def project(self):
        from rtedit.edit.project import Project
        if not self.paths:
            raise RteditError("the built-in demo motions have no files: export them as BVH first "
                              "(File > Export), then open those files to save a project")
        return Project(list(self.paths), self.settings, EditStack(self.state.edit_records()))

    def save_project(self, path: str, *, force: bool = True) -> None:
        from rtedit.edit.project import save_project
        save_project(self.project(), path, force=force)
        self._saved = _content(self.state)
        self.messages.append(f"project saved to {path}")

    def load_project(self, path: str) -> bool:
        """Open a project: its inputs, settings and edits (an undoable step; an error keeps the current project)."""
        from rtedit.edit.project import load_project
        try:
            project = load_project(path)
        except RteditError as e:
            self.report(str(e))
            return False
        if not self.open_files(project.inputs, project.settings):
            return False
        self.wait()
        if self.results.model is None:
            return False
        self.state = self._restore_records(self.state, list(project.edits.records))
        self._saved = _content(self.state)
        self.refresh()
        self._autosave()
        return True

    def _restore_records(self, state: EditState, records) -> EditState:
        """Whole-clip scales and translations before any other record become the live weights and offsets."""
        k = self.results.model.n_components_
        weights, offsets, rest = [1.0] * k, [0.0] * k, []
        anchor = state.scale_anchor
        for r in records:
            if isinstance(r, Scale) and r.frames is None and r.anchor == anchor and r.component < k \
                    and weights[r.component] == 1.0 and not rest:
                weights[r.component] = r.factor
            elif isinstance(r, Translate) and r.frames is None and r.component < k and not rest:
                offsets[r.component] = r.amount
            else:
                rest.append(r)
        return replace(state, weights=tuple(weights), offsets=tuple(offsets), records=tuple(rest))

    def _autosave(self) -> None:
        if not self.autosave or not self.paths:
            return
        from rtedit.io.safe_write import write_text
        try:
            write_text(recovery_path(), self.project().to_json(recovery_path()), force=True)
        except (OSError, RteditError) as e:
            self.messages.append(f"autosave failed: {e}")

    def set_baseline(self) -> None:
        """What is open now counts as unchanged (a set-up the user did not make, like the demo's transfer)."""
        self._saved = _content(self.state)

    @property
    def unsaved(self) -> bool:
        """Edits or settings changed since the last open, save or load."""
        return _content(self.state) != self._saved

    def close(self) -> None:
        """A clean exit: no recovery is offered next time, unless edits are unsaved (the file keeps them)."""
        if self.unsaved and self.paths and self.autosave:
            recovery_reason_path().write_text("rtedit was closed with unsaved edits.\n", encoding="utf-8")
        else:
            recovery_path().unlink(missing_ok=True)
            recovery_reason_path().unlink(missing_ok=True)
        self._pool.shutdown(wait=False, cancel_futures=True)

    # ----- export ----------------------------------------------------------------------------
    def export(self, path: str, *, force: bool = False) -> None:
        """Write the processed result (BVH, NPZ, TRC or USD, its frame time kept; a face as its mesh
        in USD) — never over an input file."""
        from rtedit.render.usd_export import save_result
        self.wait()
        motion = self.results.processed
        if motion is None:
            raise RteditError("nothing to export yet")
        if Path(path).suffix.lower() not in (".bvh", ".npz", ".trc", ".usd", ".usda", ".usdc"):
            raise RteditError(f"{path}: export writes .bvh, .npz, .trc or .usd here (images and video: the render buttons)")
        model, rig = self.results.model, None
        if self.face_mesh[0] and model is not None and model.data_.representation == "markers":
            from rtedit.app.face_scene import session_rig  # the mesh the editor draws the face on
            rig = session_rig(self, model.data_.reference)
        save_result(motion, path, rig=rig, force=force, inputs=tuple(self.paths))
        self.messages.append(f"exported to {path}")


def _content(state: EditState) -> tuple:
    """What a project would save of a state."""
    return tuple(id(i) for i in state.inputs), state.settings, tuple(state.edit_records())


def recovery_path() -> Path:
    return state_folder() / "recovery.json"


def recovery_reason_path() -> Path:
    """Why the recovery file is there, when rtedit knew (a close with unsaved edits); absent after a crash."""
    return state_folder() / "recovery-reason.txt"


def offered_path() -> Path:
    """Where a recovery file waits while the user decides (or after "Not now")."""
    return state_folder() / "recovery-offered.json"


def take_recovery() -> tuple[Path | None, str]:
    """Move an earlier run's recovery file aside and say why it is there.

    Returns
    -------
    path : Path or None
        The file to offer, or ``None`` when there is nothing to recover.
    reason : str
    """
    try:
        reason = recovery_reason_path().read_text(encoding="utf-8").strip()
    except FileNotFoundError:
        reason = "rtedit did not close cleanly last time."
    recovery_reason_path().unlink(missing_ok=True)
    if recovery_path().exists():
        os.replace(recovery_path(), offered_path())
    elif not offered_path().exists():
        return None, ""
    return offered_path(), reason
