"""The editor's state and commands, without any GUI (testable on its own).

One :class:`Session` holds the open motions, the decomposition, the edit
state (live component weights and offsets, edit records, transfer settings,
lambda) with undo and redo, and the results. Slow work (decomposing,
transferring, post-processing) runs on a worker thread; the old result stays
usable until the new one is ready. Every load or computation error is kept
in :attr:`errors` and never closes or changes the open project.
"""

from __future__ import annotations

import os
import threading
import time
import traceback
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from rtedit.edit.operations import Edit, Scale, Translate
from rtedit.edit.stack import EditStack
from rtedit.edit.transfer import TransferSpec
from rtedit.errors import RteditError


def state_folder() -> Path:
    """``$XDG_STATE_HOME/rtedit`` (default ``~/.local/state/rtedit``), created."""
    base = os.environ.get("XDG_STATE_HOME") or os.path.join(os.path.expanduser("~"), ".local", "state")
    folder = Path(base) / "rtedit"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


@dataclass(frozen=True)
class EditState:
    """Everything undo restores.

    Attributes
    ----------
    weights, offsets : tuple of float
        Live scale and translation of each component (``c = w u + o``).
    records : tuple of Edit
        Further operations (replace, merge, ranged edits, copy-and-add).
    transfer : TransferSpec or None
        Style transfer from the second clip onto the first.
    amount : float
        Lambda of the interpolation continuum (0 base, 1 stylised).
    """

    weights: tuple = ()
    offsets: tuple = ()
    records: tuple = ()
    transfer: TransferSpec | None = None
    amount: float = 1.0

    def edit_records(self) -> list[Edit]:
        """The weights and offsets as records, then the other records (what a project saves)."""
        out: list[Edit] = []
        for i, w in enumerate(self.weights):
            if w != 1.0:
                out.append(Scale(i, float(w)))
        for i, c in enumerate(self.offsets):
            if c != 0.0:
                out.append(Translate(i, float(c)))
        return out + list(self.records)


@dataclass
class Playback:
    """Timeline state: seconds, playing, loop, speed."""

    time: float = 0.0
    playing: bool = True
    loop: bool = True
    speed: float = 1.0
    animate_amount: bool = False


@dataclass
class Results:
    """What the views draw, made on the worker thread and swapped in whole."""

    model: object = None
    transfer: object = None        # TransferResult
    processed: object = None       # Motion: exactly what Export writes
    processed_for: EditState | None = None
    scores: np.ndarray | None = None


class Session:
    """The open project of the editor."""

    def __init__(self, *, autosave: bool = True):
        self.paths: list[str] = []
        self.motions: list = []
        self.names: list[str] = []
        self.settings = {"n_components": 5, "representation": "points", "seed": 0}
        self.state = EditState()
        self.undo_stack: list[EditState] = []
        self.redo_stack: list[EditState] = []
        self.results = Results()
        self.playback = Playback()
        self.errors: list[str] = []
        self.messages: list[str] = []
        self.selected: int | None = None
        self.range: tuple[int, int] | None = None
        self.autosave = autosave
        self.version = 0            # bumps when results change: views rebuild
        self.busy = ""              # what the worker is doing, for a progress indicator
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="rtedit-worker")
        self._jobs: list[Future] = []
        self._lock = threading.Lock()

    # ----- loading -------------------------------------------------------------------------
    def open_files(self, paths: list[str], settings: dict | None = None) -> bool:
        """Load files through the one loader and decompose them with ``settings``.

        On any error the open project and its settings stay as they were.
        """
        from rtedit.io import load
        loaded = []
        for p in paths:
            try:
                loaded.append(load(p))
            except RteditError as e:
                self.report(str(e))
                return False
            except Exception as e:  # a reader bug must not close the editor
                self.report(f"{p}: could not be read ({type(e).__name__}: {e})")
                return False
        self.paths = [str(Path(p).resolve()) for p in paths]
        self.settings.update(settings or {})
        self.motions = loaded
        self.names = [Path(p).stem for p in paths]
        self._reset_edits()
        self.decompose()
        return True

    def open(self, paths: list[str]) -> bool:
        """What the editor opens from a path list: one ``.json`` is a project, anything else motion files."""
        if len(paths) == 1 and paths[0].lower().endswith(".json"):
            return self.load_project(paths[0])
        return self.open_files(paths)

    def open_motions(self, motions: list, names: list[str]) -> None:
        """Open in-memory motions (the built-in demo); they have no files until saved."""
        self.paths = []
        self.motions = list(motions)
        self.names = list(names)
        self._reset_edits()
        self.decompose()

    def swap_inputs(self) -> None:
        """Turn the transfer's direction: B becomes the base and A the style.

        The clips are prepared relative to the base, so they are joined and
        decomposed again (in the background); a transfer is kept with its
        settings, its components re-picked automatically (the new
        decomposition numbers them anew) and its frame range dropped (it
        counted frames of the old base). Undo history starts afresh.
        """
        if len(self.motions) != 2:
            raise RteditError("swapping A and B needs two open motions")
        transfer = self.state.transfer
        self.paths, self.motions, self.names = self.paths[::-1], self.motions[::-1], self.names[::-1]
        self._reset_edits()
        if transfer is not None:
            self.state = EditState(transfer=replace(transfer, components="auto", frames=None))
        self.decompose()

    def _reset_edits(self) -> None:
        self.state = EditState()
        self.undo_stack.clear()
        self.redo_stack.clear()
        self.results = Results()
        self.selected = None
        self.range = None
        self.version += 1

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
        if not self._jobs:
            self.busy = ""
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
    def decompose(self, **settings) -> None:
        """(Re-)decompose the open motions in the background; the old model stays until then."""
        self.settings.update(settings)
        motions, names, s = list(self.motions), tuple(self.names), dict(self.settings)
        if not motions:
            return

        def work():
            from rtedit.decompose.style_scores import style_scores
            from rtedit.decompose import MotionICA
            from rtedit.decompose.features import features
            from rtedit.decompose.prepare import join
            from rtedit.motion.motion import Motion
            if all(isinstance(m, Motion) for m in motions):
                fd = join(motions, representation=s["representation"], names=names)
            elif len(motions) == 1:
                fd = features(motions[0])
            else:
                raise RteditError("only skeletal motions can be joined")
            import warnings
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                model = MotionICA(s["n_components"], representation=s["representation"],
                                  random_state=s["seed"]).fit(fd)
            scores = style_scores(model.sources_, fd.frame_ranges) if len(fd.frame_ranges) > 1 else None
            return model, scores

        def done(result):
            model, scores = result
            k = model.n_components_
            self.results = Results(model=model, scores=scores)
            self.state = EditState(weights=(1.0,) * k, offsets=(0.0,) * k, transfer=self.state.transfer,
                                   amount=self.state.amount)
            self.undo_stack.clear()
            self.redo_stack.clear()
            self.version += 1
            if not model.converged_:
                self.messages.append("FastICA did not converge; try another seed")
            self.refresh()

        self._submit("decomposing", work, done)

    # ----- edits with undo -----------------------------------------------------------------
    def apply(self, new_state: EditState, *, record_undo: bool = True) -> None:
        """Make ``new_state`` current; the processed result is recomputed in the background."""
        if new_state == self.state:
            return
        if record_undo:
            self.undo_stack.append(self.state)
            self.redo_stack.clear()
        self.state = new_state
        self.refresh()
        self._autosave()

    def set_live(self, weights=None, offsets=None) -> None:
        """Slider drags: change weights and offsets without an undo step (committed on release)."""
        s = self.state
        self.state = replace(s, weights=tuple(weights) if weights is not None else s.weights,
                             offsets=tuple(offsets) if offsets is not None else s.offsets)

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
        self.refresh()
        return True

    def redo(self) -> bool:
        if not self.redo_stack:
            return False
        self.undo_stack.append(self.state)
        self.state = self.redo_stack.pop()
        self.refresh()
        return True

    def set_weight(self, i: int, value: float) -> None:
        w = list(self.state.weights)
        w[i] = float(value)
        self.apply(replace(self.state, weights=tuple(w)))

    def push_record(self, record: Edit) -> None:
        self.apply(replace(self.state, records=self.state.records + (record,)))

    def set_transfer(self, spec: TransferSpec | None) -> None:
        self.apply(replace(self.state, transfer=spec))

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
        return EditStack(state.edit_records()).replay(self.results.model, load_model=load_model)

    def refresh(self) -> None:
        """Recompute the post-processed result (export-equal) for the current state, in the background."""
        model = self.results.model
        if model is None:
            return
        state = self.state
        motions = list(self.motions)

        def work():
            from rtedit.decompose.model_file import load_model
            from rtedit.edit.result import clip_result
            from rtedit.edit.transfer import stylise
            edited = EditStack(state.edit_records()).replay(model, load_model=load_model)
            if state.transfer is not None and len(model.data_.clips) >= 2:
                tr = stylise(model, replace(state.transfer, amount=state.amount), edited)
                return state, tr, tr.motion
            if not state.edit_records() and hasattr(motions[0], "skeleton"):
                return state, None, motions[0]
            return state, None, clip_result(model, edited.x, 0)

        def done(result):
            st, tr, motion = result
            if st == self.state:
                self.results = replace(self.results, transfer=tr, processed=motion, processed_for=st)
                self.version += 1

        self._submit("post-processing", work, done)

    @property
    def processed_is_current(self) -> bool:
        return self.results.processed is not None and self.results.processed_for == self.state

    def project_file(self, path: str) -> bool:
        """Project a motion that was not in the training set into the current model (5.1.5).

        The projected motion becomes the edited motion; an error keeps the project.
        """
        from rtedit.decompose.project_into import project_into
        from rtedit.io import load
        if self.results.model is None:
            self.report("decompose a motion first: projection needs a model")
            return False
        try:
            motion = load(path)
            model = project_into(self.results.model, motion)
        except RteditError as e:
            self.report(str(e))
            return False
        k = model.n_components_
        self.motions, self.names = [motion], [Path(path).stem]
        self.paths = []  # a projection is exported, not saved as a project of its inputs
        self.results = Results(model=model)
        self.state = EditState(weights=(1.0,) * k, offsets=(0.0,) * k)
        self.undo_stack.clear()
        self.redo_stack.clear()
        self.version += 1
        self.messages.append(f"{path} projected into the model; export the result to keep it")
        self.refresh()
        return True

    # ----- projects --------------------------------------------------------------------------
    def project(self):
        from rtedit.edit.project import Project
        if not self.paths:
            raise RteditError("the built-in demo motions have no files: export them as BVH first "
                              "(File > Export), then open those files to save a project")
        dec = {"n_components": self.settings["n_components"], "representation": self.settings["representation"],
               "seed": self.settings["seed"]}
        return Project(list(self.paths), None, dec, EditStack(self.state.edit_records()), self.state.transfer)

    def save_project(self, path: str, *, force: bool = True) -> None:
        from rtedit.edit.project import save_project
        save_project(self.project(), path, force=force)
        self.messages.append(f"project saved to {path}")

    def load_project(self, path: str) -> bool:
        """Open a project: its inputs, settings and edits (an error keeps the current project)."""
        from rtedit.edit.project import load_project
        try:
            project = load_project(path)
        except RteditError as e:
            self.report(str(e))
            return False
        settings = {k: v for k, v in project.decomposition.items() if k in ("n_components", "representation", "seed")}
        if not self.open_files(project.inputs, settings):
            return False
        self.wait()
        self._restore_records(list(project.edits.records), project.transfer)
        return True

    def _restore_records(self, records, transfer) -> None:
        k = self.results.model.n_components_ if self.results.model is not None else 0
        weights, offsets, rest = [1.0] * k, [0.0] * k, []
        for r in records:
            if isinstance(r, Scale) and r.frames is None and r.component < k and weights[r.component] == 1.0 \
                    and not rest:
                weights[r.component] = r.factor
            elif isinstance(r, Translate) and r.frames is None and r.component < k and not rest:
                offsets[r.component] = r.amount
            else:
                rest.append(r)
        self.state = EditState(tuple(weights), tuple(offsets), tuple(rest), transfer, 1.0)
        self.undo_stack.clear()
        self.redo_stack.clear()
        self.refresh()

    def _autosave(self) -> None:
        if not self.autosave or not self.paths:
            return
        try:
            text = self.project().to_json(recovery_path())
            tmp = recovery_path().with_suffix(".tmp")
            tmp.write_text(text, encoding="utf-8")
            os.replace(tmp, recovery_path())
        except (OSError, RteditError) as e:
            self.messages.append(f"autosave failed: {e}")

    def close(self) -> None:
        """A clean exit: no recovery is offered next time."""
        try:
            recovery_path().unlink()
        except FileNotFoundError:
            pass
        self._pool.shutdown(wait=False, cancel_futures=True)

    # ----- export ----------------------------------------------------------------------------
    def export(self, path: str, *, force: bool = False) -> None:
        """Write the processed result (BVH, NPZ points) — never over an input file."""
        self.wait()
        motion = self.results.processed
        if motion is None:
            raise RteditError("nothing to export yet")
        ext = Path(path).suffix.lower()
        inputs = tuple(self.paths)
        if ext == ".bvh":
            from rtedit.io.bvh_writer import write_bvh
            write_bvh(motion, path, force=force, inputs=inputs)
        elif ext == ".npz":
            from rtedit.decompose.model_file import save_model
            from rtedit.motion.kinematics import positions
            save_model(self.results.model, path, force=force, inputs=inputs,
                       extra={"result_positions": positions(motion), "result_fps": np.array(motion.fps)})
        else:
            raise RteditError(f"{path}: export writes .bvh or .npz here (images and video: the render buttons)")
        self.messages.append(f"exported to {path}")


def recovery_path() -> Path:
    return state_folder() / "recovery.json"
