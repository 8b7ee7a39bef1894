"""What the editor's 3-D views draw, kept in step with the session.

Tracks are rebuilt only when the session's results change (a new model, a
new processed result, new edit records); live weights and offsets are
written into the GPU tracks in place each frame, so a slider change costs
one small upload and shows on the next frame.

A, B and the result stand in fixed lanes (:func:`~rtedit.render.compose.lane_offsets`,
the same as ``rtedit render``'s), laid out once per opened inputs: the
result's lane is measured on A (the result walks A's path), so the live
preview and the processed result stand in the same place, whichever is shown.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from rtedit.decompose.model_file import load_model
from rtedit.edit.stack import EditStack
from rtedit.render.camera import PRESETS
from rtedit.render.compose import View, footprint, frame_view, lane_offsets
from rtedit.render.layers import PALETTE
from rtedit.decompose.particles import is_particles
from rtedit.render.particle_layer import ParticleLayer
from rtedit.render.particle_tracks import is_particle_model
from rtedit.render.tracks import ModelTrack, MotionTrack
from rtedit.render.views import COLOURS, component_grid, model_track, track_for


def _drawn_whole(motion) -> bool:
    """Whether the main view draws ``motion`` as it is: a skeleton, or particles (markers are faces or the grid)."""
    return hasattr(motion, "skeleton") or is_particles(motion)


class EditorScenes:
    """Tracks and views of the main view and the component grid."""

    def __init__(self, ctx, session, renderer):
        self.ctx = ctx
        self.session = session
        self.renderer = renderer
        self.version = -1
        self.preview_key = None
        self.inputs: list = []
        self.preview: ModelTrack | None = None
        self.processed: MotionTrack | None = None
        self.processed_motion = None
        self.grid: list[View] = []
        self.groups = None  # the shown components (after merges) of the grid and the Edits panel
        self.grid_key = None  # what the grid was built for: results, size, records, faces
        self.faces_in_grid = False  # a marker model on a face rig: the grid's cells as faces
        self.main_camera = None  # the main view's framing (target, distance); the interface sets the angles
        self.framed_result = False  # whether the framing saw a result (its lane) too
        self._main_key = None
        self._main_view = None
        self.shown_amount: float | None = None  # lambda the preview plays while it is animated
        self.inputs_key = None
        self.lane_yaw = PRESETS["three-quarter"][0]  # the view the lanes run across
        self.lanes: list = []  # world offsets of the lanes of A, (B,) and the result
        self.trails = False  # particles: their trajectories and the plume's top in the main view

    # ----- rebuilding ------------------------------------------------------------------------
    def update(self, main_size, grid_size) -> None:
        s = self.session
        if id(s.state.inputs) != self.inputs_key:
            self._rebuild_inputs()
            self.inputs_key = id(s.state.inputs)
        self.version = s.version
        key = (s.state.records, s.state.transfer, s.state.settings.pure, id(s.results.model), self.shown_amount)
        if key != self.preview_key and s.results.model is not None:
            self._rebuild_preview()
            self.preview_key = key
        if s.results.processed is not self.processed_motion:
            self._rebuild_processed()
        grid_key = (s.version, tuple(grid_size), s.state.records, self.faces_in_grid)
        if s.results.model is not None and grid_key != self.grid_key:
            self.grid_key = grid_key
            self._rebuild_grid(grid_size)
        self._live_weights()

    def frame(self, size, yaw: float, pitch: float, follow: bool = True) -> None:
        """Frame the main view on what it shows (:func:`~rtedit.render.compose.frame_view`)."""
        result = self.result_track()
        tracks = self.inputs + ([result] if result else [])
        if tracks:
            self.main_camera = frame_view(tracks, size, yaw=yaw, pitch=pitch, follow=follow)
            self.framed_result = result is not None

    def _rebuild_inputs(self) -> None:
        s = self.session
        self._release(self.inputs)
        self.inputs = [track_for(self.ctx, m, label=f"{'AB'[i] if i < 2 else i + 1}: {n}", color=COLOURS[i % 2])
                       for i, (m, n) in enumerate(zip(s.motions, s.names)) if _drawn_whole(m)][:2]
        self.main_camera = None
        self._lay_lanes()

    def set_lane_yaw(self, yaw: float) -> None:
        """Lay the lanes out across the view of a camera at ``yaw`` (a preset's)."""
        if yaw != self.lane_yaw:
            self.lane_yaw = yaw
            self._lay_lanes()

    def _lay_lanes(self) -> None:
        """Lanes of A, B and the result; the result's takes A's path and the widest body reach."""
        self.lanes = []
        self._main_key = None  # the view measures its start again
        if not self.inputs:
            return
        prints = [footprint(tr, self.lane_yaw) for tr in self.inputs]
        result = replace(prints[0], body=(min(p.body[0] for p in prints), max(p.body[1] for p in prints)),
                         height=max(p.height for p in prints))
        self.lanes = lane_offsets(prints + [result], self.lane_yaw)
        for tr, offset in zip(self.inputs, self.lanes):
            tr.place(offset)
        self._place_results()

    def _place_results(self) -> None:
        for tr in (self.preview, self.processed):
            if tr is not None and self.lanes:
                tr.place(self.lanes[-1])

    def _base_sources(self):
        """Sources of the base clip after the non-weight records (and the transfer), for the GPU preview."""
        s = self.session
        model = s.results.model
        (a0, a1) = model.data_.frame_ranges[0]
        edited = EditStack(list(s.state.records)).replay(model, load_model=load_model)
        if s.state.transfer is not None and len(model.data_.clips) >= 2 and s.state.transfer.timing == "base":
            from rtedit.edit.transfer import transferred
            spec = s.state.transfer
            if self.shown_amount is not None:
                spec = replace(spec, amount=self.shown_amount)
            return transferred(model, spec, edited, pure=s.state.settings.pure).sources
        return edited.sources[a0:a1]

    def _rebuild_preview(self) -> None:
        s = self.session
        model = s.results.model
        self._release([self.preview] if self.preview else [])
        self.preview = None
        particles = is_particle_model(model)
        if model.data_.representation != "points" and not particles:
            return
        try:
            sources = self._base_sources()
        except Exception as e:  # a bad setting must not break drawing: report it
            s.report(f"preview: {e}")
            return
        clip = model.data_.clips[0] if getattr(model.data_, "clips", None) else None
        turn = None if clip is None else (clip.turned_by, clip.motion.root_positions[0])  # the file's frame
        self.preview = model_track(self.ctx, model, sources=sources, frames=model.data_.frame_ranges[0],
                                   keep_residual=not particles, label="result (preview)", color=PALETTE["result"],
                                   turn=turn)
        self._place_results()

    def _rebuild_processed(self) -> None:
        s = self.session
        self._release([self.processed] if self.processed else [])
        self.processed = None
        self.processed_motion = s.results.processed
        if self.processed_motion is not None and _drawn_whole(self.processed_motion):
            self.processed = track_for(self.ctx, self.processed_motion, label="result", color=PALETTE["result"])
            self._place_results()

    def _rebuild_grid(self, size) -> None:
        s = self.session
        model = s.results.model
        for v in self.grid:
            self._release(v.tracks)
        self.grid = []
        edited = EditStack(list(s.state.records)).replay(model, load_model=load_model)
        self.groups = edited.groups
        if model.data_.representation not in ("points", "markers"):
            return
        if self.faces_in_grid and model.data_.representation == "markers":
            self.grid = self._face_grid(model, edited, size)
            if self.grid:
                return
        self.grid = component_grid(self.ctx, model, size, sources=edited.sources, groups=edited.groups)

    def _face_grid(self, model, edited, size) -> list:
        """The component grid as faces (the base take's rows), when a face rig knows the markers."""
        from rtedit.app.face_scene import session_rig
        from rtedit.errors import RteditError
        from rtedit.render.face_views import face_grid
        try:
            rig = session_rig(self.session, model.data_.reference)
        except RteditError:
            return []
        if rig is None:
            return []
        a, b = model.data_.frame_ranges[0]
        return face_grid(self.ctx, model, size, rig=rig, take=0, sources=edited.sources[a:b], groups=edited.groups)

    def _live_weights(self) -> None:
        s = self.session
        w = np.asarray(s.state.weights, dtype=np.float64)
        o = np.asarray(s.state.offsets, dtype=np.float64)
        if w.size == 0:
            return
        anchor = s.state.scale_anchor
        for tr in ([self.preview] if self.preview else []) + [v.tracks[0] for v in self.grid]:
            if tr.weights.shape == w.shape:
                tr.weights[:] = w
                # Scales about frame F: u' = u(F) + w (u - u(F)) = w u + (1 - w) u(F).
                tr.offsets[:] = o if anchor is None else o + (1.0 - w) * tr.sources[anchor]

    def _release(self, tracks) -> None:
        for tr in tracks:
            if tr is not None:
                self.renderer.forget(tr.layer)
                tr.layer.recon.release()

    # ----- what to draw ----------------------------------------------------------------------
    def result_track(self):
        """The processed result when it matches the current edits, else the live preview."""
        if self.session.processed_is_current and self.processed is not None and self.shown_amount is None:
            return self.processed
        return self.preview or self.processed

    def main_views(self, size, camera=None, follow: bool = True) -> list[View]:
        """The main view through ``camera`` (default the framing), kept between frames
        (it caches its floor, body size and start)."""
        result = self.result_track()
        tracks = self.inputs + ([result] if result else [])
        camera = camera or self.main_camera
        if not tracks or camera is None:
            return []
        for tr in tracks:
            if isinstance(tr.layer, ParticleLayer):
                tr.layer.show_trails = self.trails
        key = (tuple(id(t) for t in tracks), tuple(size))
        if self._main_key != key:
            # The same inputs with another result (the preview, the processed one): the ground stays put.
            kept = self._main_view.floor if self._main_key and self._main_key[0][:len(self.inputs)] == key[0][
                :len(self.inputs)] else None
            self._main_key = key
            self._main_view = View(tracks, camera, (0, 0) + tuple(size), floor=kept)
        self._main_view.camera, self._main_view.follow = camera, follow
        return [self._main_view]
