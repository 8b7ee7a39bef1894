"""What the editor draws for faces (marker models), kept in step with the session.

A session whose model is fitted on marker takes that a face rig knows
(:func:`~rtedit.render.face_views.rig_for`: rtedit's layout, OpenFace's 68
landmarks) is drawn as faces: A (the base take) and B (the emotion's take)
reconstructed from the edited sources with the live weights and offsets,
side by side like the paper's Fig. 5 and 6, with the result beside them;
the Face panel's face carries the selected component's influence as a heat
map (the component grid drawn as faces is
:class:`~rtedit.app.scenes.EditorScenes`'s, which the Components panel
reads). Tracks are rebuilt only when the results change (a model, edit
records, the transfer's settings other than its mix); weights, offsets and
the mix are written into them in place each frame, so a slider costs k
numbers on the next frame. The result of an emotion transfer on A's timing
is drawn from its sources at lambda, ``base + lambda step``
(:class:`~rtedit.edit.face_emotion.EmotionTransfer`), so the mix and the
interpolation continuum (0: A, 1: A with B's emotion in full) play live.
"""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

import numpy as np

from rtedit.decompose.model_file import load_model
from rtedit.edit.stack import EditStack
from rtedit.render.compose import View
from rtedit.render.face_layer import FaceMarkerTrack, FaceModelTrack
from rtedit.render.face_views import face_camera, face_cells


def session_rig(session, reference):
    """The face rig a session's marker model is drawn on, or ``None``.

    The session's ``face_mesh`` (``rtedit view --mesh MESH.obj [--markers
    MAP.json]``) when given, else the rig the markers' names say
    (:func:`~rtedit.render.face_views.rig_for`); built once per model.
    """
    mesh, marker_map = session.face_mesh
    rest = reference.positions[0] if mesh and not marker_map else None
    return _rig(tuple(reference.names), reference.n_points, mesh, marker_map,
                None if rest is None else rest.tobytes())


@lru_cache(maxsize=4)
def _rig(names: tuple, n_points: int, mesh, marker_map, rest: bytes | None):
    from rtedit.render.face_views import rig_for
    rest = None if rest is None else np.frombuffer(rest, dtype=np.float64).reshape(n_points, 3)
    return rig_for(names, n_points, mesh=mesh, marker_map=marker_map, rest=rest)


class FaceScene:
    """Face tracks of a session's marker model: A, B, the result and the heat face."""

    def __init__(self, ctx, session, renderer):
        self.ctx, self.session, self.renderer = ctx, session, renderer
        self.rig = None
        self.rig_key = None         # (model, face mesh) the rig was made for
        self.key = None
        self.sides: list = []       # A, B (FaceModelTrack)
        self.result = None          # the result (FaceModelTrack from a transfer, else FaceMarkerTrack)
        self.result_key = None
        self.edited = None          # the edit records' EditResult (A's and B's sources)
        self.continuum = False      # the result plays the interpolation continuum (set by the Face panel)
        self.shown_amount = None    # lambda the result shows while it plays the continuum
        self.applied_amount = None  # lambda of the result's sources now
        self._steps = None          # (base, step) of an emotion transfer drawn from its sources
        self.heat = None            # the Face panel's face
        self.heat_key = None
        self.cameras: dict = {}     # framing per purpose and cell size
        self.views: dict = {}       # views per purpose, tracks and cells

    # ----- what is there ---------------------------------------------------------------------
    def active(self) -> bool:
        """Whether the session's model is drawn as faces."""
        model = self.session.results.model
        if model is None or model.data_.representation != "markers":
            self._release_all()
            self.rig, self.rig_key, self.key = None, None, None
            return False
        rig_key = (id(model), self.session.face_mesh)
        if rig_key != self.rig_key:  # once per model and mesh: a mesh that fails is reported once
            from rtedit.errors import RteditError
            self.rig_key = rig_key
            try:
                self.rig = session_rig(self.session, model.data_.reference)
            except RteditError as e:
                self.session.report(f"face: {e}")
                self.rig = None
        return self.rig is not None

    def update(self, selected_members) -> None:
        """Rebuild what the results changed; the live weights and the heat of the selected component."""
        s = self.session
        model = s.results.model
        key = (id(model), s.state.records)
        if key != self.key:
            self._release(([self.heat] if self.heat else []) + self.sides)
            self.key = key
            self.cameras, self.views = {}, {}
            self.edited = EditStack(list(s.state.records)).replay(model, load_model=load_model)
            fd = model.data_
            names = list(s.names) + [""] * len(fd.frame_ranges)
            self.sides = []
            for i, (a, b) in enumerate(fd.frame_ranges[:2]):
                self.sides.append(FaceModelTrack(self.ctx, model, self.rig, take=i,
                                                 sources=self.edited.sources[a:b], label=f"{'AB'[i]}: {names[i]}"))
            self.heat = self.sides[0].alias()  # A again (its mesh, one set of passes), with the heat map
            self.heat_key = None
        spec = s.state.transfer
        result_key = (key, None if spec is None else replace(spec, amount=1.0),
                      None if spec is not None else s.results.processed)
        if result_key != self.result_key:
            self._release([self.result] if self.result else [])
            self.result_key, self.result, self._steps = result_key, None, None
            self.result = self._result_track(model, spec, s.results.processed)
            self.shown_amount = self.applied_amount = None
        members = tuple(selected_members)
        if members != self.heat_key and self.heat is not None:
            self.heat_key = members
            self.heat.layer.set_heat(sum(self.heat.influence(i) for i in members) / len(members) if members
                                     else None)
        self._live_weights()

    def _result_track(self, model, spec, processed):
        """The result as a face. With an emotion transfer on A's timing: its sources on A's head motion
        (k numbers a frame, as A and B, drawn from the components as they are), the transfer made here at
        lambda 1 on the edit records' sources, so that the mix and the continuum are ``base + lambda step``
        and the live weights and offsets act on it as on A and B (a scale or an offset of the sources
        commutes with the transfer). Else the processed result's markers through the rig's map; ``None``
        when there are none."""
        label = "result: A with B's emotion"
        if spec is not None and spec.timing == "base" and len(model.data_.frame_ranges) >= 2:
            from rtedit.edit.face_emotion import transfer_emotion
            from rtedit.errors import RteditError
            try:
                full = transfer_emotion(model, replace(spec, amount=1.0), self.edited)
            except RteditError as e:
                self.session.report(f"face view: {e}")
                return None
            self._steps = (full.sources - full.step, full.step)
            return FaceModelTrack(self.ctx, model, self.rig, take=0, sources=full.sources, label=label)
        if processed is None or getattr(processed, "kind", "") != "markers":
            return None
        from rtedit.render.face_views import on_rig
        points, _ = on_rig(processed, self.rig)
        return FaceMarkerTrack(self.ctx, points, self.rig, label="result")

    def _live_weights(self) -> None:
        s = self.session
        w, o = np.asarray(s.state.weights, dtype=np.float64), np.asarray(s.state.offsets, dtype=np.float64)
        for tr in self.sides + ([self.result] if self._steps is not None else []):
            if w.size and tr.weights.shape == w.shape:
                tr.weights[:] = w
                tr.offsets[:] = o

    def can_play_continuum(self) -> bool:
        """Whether the result plays the continuum live (an emotion transfer on A's timing)."""
        return self._steps is not None

    def _play_continuum(self, time_s: float) -> None:
        """The result's sources at lambda: swept 0 -> 1 -> 0 over A's length while :attr:`continuum` is on
        (:attr:`shown_amount`), else the edit's own mix."""
        from rtedit.app.actions import duration
        if self._steps is None:
            return
        self.shown_amount = (0.5 - 0.5 * np.cos(2 * np.pi * time_s / max(duration(self.session), 1e-6))
                             if self.continuum else None)
        lam = self.session.state.amount if self.shown_amount is None else self.shown_amount
        if lam != self.applied_amount:
            base, step = self._steps
            self.result.sources = base + lam * step
            self.applied_amount = lam

    def prepare(self, renderer, time_s: float) -> None:
        """Every face track's frame at ``time_s`` and its compute passes, before anything is drawn."""
        from rtedit.render import face_layer
        self._play_continuum(time_s)
        for tr in self.sides + [t for t in (self.result,) if t is not None]:
            tr.current = min(time_s * tr.fps, tr.n_frames - 1)
            tr.set_frame(tr.current)
            face_layer.prepare(renderer, tr.layer)

    # ----- views -------------------------------------------------------------------------------
    def _framed(self, purpose: str, tracks, cell, camera) -> object:
        """The faces' framing for ``cell`` (made once), turned and zoomed by the interface's camera."""
        key = (purpose, tuple(cell[2:]))
        if key not in self.cameras:
            self.cameras[key] = face_camera(tracks[:1], cell[2:], {"yaw": 0.0, "pitch": 0.0})
        base = self.cameras[key]
        if camera is None:
            return face_camera(tracks[:1], cell[2:], None)
        return replace(base, yaw=float(camera.yaw), pitch=float(camera.pitch),
                       distance=base.distance * float(camera.zoom))

    def _views(self, purpose: str, tracks, cells, camera) -> list[View]:
        """Views of ``tracks`` in ``cells``, kept between frames (they measure their floor and size once)."""
        key = (purpose, tuple(id(t) for t in tracks), tuple(cells))
        views = self.views.get(key)
        if views is None:
            self.views = {k: v for k, v in self.views.items() if k[0] != purpose}
            views = self.views[key] = [View([tr], None, cell, follow=False, ground=False)
                                       for tr, cell in zip(tracks, cells)]
        cam = self._framed(purpose, tracks, cells[0], camera)
        for v in views:
            v.camera = cam
        return views

    def side_by_side(self, size, camera=None) -> list[View]:
        """A, B and the result (when there is one), each in a cell of its own, one framing."""
        tracks = self.sides + ([self.result] if self.result is not None else [])
        if not tracks:
            return []
        return self._views("sides", tracks, face_cells(len(tracks), size), camera)

    def heat_views(self, size, markers: bool, camera=None) -> list[View]:
        """The Face panel's face: A with the live weights and the selected component's heat map."""
        if self.heat is None:
            return []
        self.heat.layer.show_markers = markers
        return self._views("heat", [self.heat], [(0, 0) + tuple(size)], camera)

    # ----- releasing ---------------------------------------------------------------------------
    def _release(self, tracks) -> None:
        for tr in tracks:
            if tr is not None:
                self.renderer.forget(tr.layer)
                if tr.layer.source is None:  # an alias holds its source's reconstruction
                    tr.layer.recon.release()

    def _release_all(self) -> None:
        self._release([self.heat, self.result] + self.sides)
        self.sides, self.result, self.heat = [], None, None
        self._steps, self.shown_amount, self.result_key = None, None, None
        self.heat_key = None
