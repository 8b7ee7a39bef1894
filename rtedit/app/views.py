"""The editor's 3-D views: offscreen targets drawn before ImGui's frame, shown as images."""

from __future__ import annotations

import numpy as np

from rtedit.app.session import Session
from rtedit.app.ui_state import UiState


class ViewTargets:
    """The main view's and the component grid's frame renderers on the window's GL context.

    Attributes
    ----------
    main, grid, face : FrameRenderer or None
    main_size, grid_size, face_size : (int, int) or None
        Pixel sizes the panels had on the previous frame (the Face panel's
        only while it is shown: it asks again each frame).
    main_views_drawn : list of View
        What the main view drew last (labels and tests read it).
    """

    def __init__(self, session: Session, ui: UiState):
        from rtedit.app.face_scene import FaceScene
        from rtedit.app.scenes import EditorScenes
        from rtedit.render.context import attach_context
        from rtedit.render.renderer import Renderer
        self.session, self.ui = session, ui
        self.ctx = attach_context()
        self.renderer = Renderer(self.ctx)
        self.scenes = EditorScenes(self.ctx, session, self.renderer)
        self.faces = FaceScene(self.ctx, session, self.renderer)
        self.main = None
        self.grid = None
        self.face = None
        self.main_size = None
        self.grid_size = None
        self.face_size = None
        self.main_views_drawn: list = []

    def _target(self, attr: str, size):
        from rtedit.render.compose import FrameRenderer
        size = (max(64, int(size[0]) // 8 * 8), max(64, int(size[1]) // 8 * 8))
        fr = getattr(self, attr)
        if fr is None or fr.size != size:
            if fr is not None:
                fr.release()
            fr = FrameRenderer(self.ctx, size, self.renderer)
            setattr(self, attr, fr)
        return fr

    def render(self, time: float) -> None:
        """Draw every 3-D view offscreen, together, before ImGui starts its frame.

        With software GL on X a framebuffer switch in the middle of ImGui's
        frame forces the window's pending work through; drawing all views in
        one batch here keeps that to one switch per frame. Sizes come from
        the panels of the previous frame, so a change still shows on the next frame.
        """
        s, ui = self.session, self.ui
        faces = self.faces.active()
        self.scenes.faces_in_grid = faces and ui.face_grid
        if faces:
            from rtedit.app.actions import selected_members
            self.faces.update(selected_members(s, ui) if ui.face_heat else ())
            # Every face's compute passes before any view draws: a dispatch after draws makes a software
            # rasteriser finish them first. The views' own passes then find nothing moved and skip.
            self.faces.prepare(self.renderer, time)
        if self.main_size is not None:
            fr = self._target("main", self.main_size)
            self.scenes.update(fr.size, self.grid.size if self.grid else (640, 360))
            if faces:
                views = self.faces.side_by_side(fr.size, ui.camera)
            else:
                views = self.scenes.main_views(fr.size, self._main_camera(fr.size), ui.camera.follow)
            if views:
                fr.draw(views, time)
                fr.target.resolve()
                if ui.frame_overlay:
                    from rtedit.render.compose import caption_at
                    fr.draw_overlay(caption_at(views))
                self._probe_main(fr, views, time)
            self.main_views_drawn = views
        if self.grid_size is not None and s.results.model is not None:
            fr = self._target("grid", self.grid_size)
            self.scenes.update(self.main.size if self.main else (640, 360), fr.size)
            if self.scenes.grid:
                fr.draw(self.scenes.grid, time)
                fr.target.resolve()
        if self.face_size is not None and faces:
            fr = self._target("face", self.face_size)
            views = self.faces.heat_views(fr.size, ui.face_markers, ui.camera)
            if views:
                fr.draw(views, time)
                fr.target.resolve()
                self._probe_face(fr)
        self.face_size = None  # drawn again when the Face panel, shown, asks for it
        self.restore_gl()

    def _main_camera(self, size):
        """The main view's camera from the interface's controls, framed when asked to (or first)."""
        from rtedit.render.camera import PRESETS, Camera
        c, scenes = self.ui.camera, self.scenes
        scenes.set_lane_yaw(PRESETS[c.preset][0])
        if c.reframe or scenes.main_camera is None:
            scenes.frame(size, c.yaw, c.pitch, c.follow)
            if scenes.main_camera is None:
                return None
            c.zoom, c.pan, c.reframe = 1.0, (0.0, 0.0, 0.0), False
        elif not scenes.framed_result and scenes.result_track() is not None:
            scenes.frame(size, c.yaw, c.pitch, c.follow)  # the result came after the framing: its lane too
        base = scenes.main_camera
        target = tuple(float(t + p) for t, p in zip(base.target, c.pan))
        return Camera(target, base.distance * c.zoom, c.yaw, c.pitch, base.fov)

    def restore_gl(self) -> None:
        """Give the window's framebuffer and state back to ImGui after an offscreen draw."""
        self.ctx.screen.use()
        self.ctx.disable(self.renderer.moderngl.DEPTH_TEST)

    @staticmethod
    def show(fr) -> None:
        """A view's image at its own size, where the ImGui cursor is."""
        from imgui_bundle import imgui
        imgui.image(imgui.ImTextureRef(fr.target.texture.glo), imgui.ImVec2(*fr.size),
                    imgui.ImVec2(0, 1), imgui.ImVec2(1, 0))

    def _probe_face(self, fr) -> None:
        """The Face panel's pixels, read on the GL thread for GUI tests."""
        if self.ui.probe.get("enabled"):
            fr.target.resolved.use()
            img = np.frombuffer(fr.target.resolved.read(components=3, alignment=1), np.uint8)
            self.ui.probe["face_pixels"] = img.reshape(fr.size[1], fr.size[0], 3)[::-1].copy()
            self.ui.probe["face_frame"] = self.ui.frames

    def _probe_main(self, fr, views, time: float) -> None:
        """GL-thread read-backs for GUI tests (the test thread cannot make GL calls)."""
        probe = self.ui.probe
        if not probe.get("enabled"):
            return
        fr.target.resolved.use()
        img = np.frombuffer(fr.target.resolved.read(components=3, alignment=1), np.uint8)
        probe["main_pixels"] = img.reshape(fr.size[1], fr.size[0], 3)[::-1].copy()
        probe["frame"] = self.ui.frames
        preview = self.scenes.preview
        if preview is not None:
            t = min(time * preview.fps, preview.n_frames - 1)
            preview.set_frame(t)
            gpu = self.renderer.capture(preview.layer.recon)
            root = getattr(preview.layer, "ground_root", None)  # a game rig's ground marker, not the body
            probe["preview_gpu"] = gpu if root is None else np.delete(gpu, root, axis=0)
            probe["preview_cpu"] = preview.positions_at(t)
            probe["screen_result"] = views[0].camera_now.project(probe["preview_gpu"], *fr.size)
