"""What the editor draws for faces (marker models), kept in step with the session.

A session whose model is fitted on marker takes that a face rig knows
(:func:`~rtedit.render.face_views.rig_for`: rtedit's layout, OpenFace's 68
landmarks) is drawn as faces: A (the base take) and B (the emotion's take)
reconstructed from the edited sources with the live weights and offsets,
side by side like the paper's Fig. 5 and 6, with the processed result (the
transfer) beside them; the Face panel's face carries the selected
component's influence as a heat map (the component grid drawn as faces is
:class:`~rtedit.app.scenes.EditorScenes`'s, which the Components panel
reads). Tracks are rebuilt only when the results change (a model, edit
records, a processed result); weights and offsets are written into them in
place each frame, so a slider costs k numbers on the next frame.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from rtedit.decompose.model_file import load_model
from rtedit.edit.stack import EditStack
from rtedit.render.compose import View
from rtedit.render.face_layer import FaceMarkerTrack, FaceModelTrack
from rtedit.render.face_views import face_camera, face_cells


class FaceScene:
    """Face tracks of a session's marker model: A, B, the result and the heat face."""

    def __init__(self, ctx, session, renderer):
        self.ctx, self.session, self.renderer = ctx, session, renderer
        self.rig = None
        self.key = None
        self.sides: list = []       # A, B (FaceModelTrack)
        self.result = None          # the processed result (FaceMarkerTrack)
        self.result_motion = None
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
            self.rig, self.key = None, None
            return False
        if self.rig is None or self.key is None or self.key[0] != id(model):
            from rtedit.errors import RteditError
            from rtedit.render.face_views import rig_for
            ref = model.data_.reference
            try:
                self.rig = rig_for(ref.names, ref.n_points)
            except RteditError:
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
            edited = EditStack(list(s.state.records)).replay(model, load_model=load_model)
            fd = model.data_
            names = list(s.names) + [""] * len(fd.frame_ranges)
            self.sides = []
            for i, (a, b) in enumerate(fd.frame_ranges[:2]):
                self.sides.append(FaceModelTrack(self.ctx, model, self.rig, take=i, sources=edited.sources[a:b],
                                                 label=f"{'AB'[i]}: {names[i]}"))
            self.heat = self.sides[0].alias()  # A again (its mesh, one set of passes), with the heat map
            self.heat_key = None
        if s.results.processed is not self.result_motion:
            self._release([self.result] if self.result else [])
            self.result, self.result_motion = None, s.results.processed
            self.result = self._result_track(model, s.results.transfer, self.result_motion)
        members = tuple(selected_members)
        if members != self.heat_key and self.heat is not None:
            self.heat_key = members
            self.heat.layer.set_heat(sum(self.heat.influence(i) for i in members) / len(members) if members
                                     else None)
        self._live_weights()

    def _result_track(self, model, transfer, motion):
        """The processed result as a face: from the emotion transfer's sources on A's head motion when it
        kept A's timing (k numbers a frame, as A and B, drawn from the components as they are), else
        the result's markers through the rig's map; ``None`` when it is not markers."""
        label = "result: A with B's emotion"
        sources = getattr(transfer, "sources", None)
        if (getattr(transfer, "model", None) is model and sources is not None
                and transfer.figures.get("timing") == "base"):
            return FaceModelTrack(self.ctx, model, self.rig, take=0, sources=sources, label=label)
        if motion is None or getattr(motion, "kind", "") != "markers":
            return None
        from rtedit.render.face_views import on_rig
        points, _ = on_rig(motion, self.rig)
        return FaceMarkerTrack(self.ctx, points, self.rig, label=label)

    def _live_weights(self) -> None:
        s = self.session
        w, o = np.asarray(s.state.weights, dtype=np.float64), np.asarray(s.state.offsets, dtype=np.float64)
        for tr in self.sides:
            if w.size and tr.weights.shape == w.shape:
                tr.weights[:] = w
                tr.offsets[:] = o

    def prepare(self, renderer, time_s: float) -> None:
        """Every face track's frame at ``time_s`` and its compute passes, before anything is drawn."""
        from rtedit.render import face_layer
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
        self.sides, self.result, self.result_motion, self.heat = [], None, None, None
        self.heat_key = None
