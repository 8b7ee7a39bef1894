"""The interactive editor: a hello_imgui window on GLFW with dockable panels.

The app owns the window; the ModernGL renderer draws the 3-D views into
offscreen targets shown as ImGui images. Panels are plain functions of the
:class:`~rtedit.app.session.Session`. The dock layout is remembered in the
user's state folder (``$XDG_STATE_HOME/rtedit``).
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from rtedit.app.session import Session, recovery_path, state_folder
from rtedit.edit.postprocess import PostOptions
from rtedit.edit.transfer import TransferSpec
from rtedit.errors import RteditError
from rtedit.motion.representations import REPRESENTATIONS
from rtedit.render.encode import frame_count
from rtedit.render.views import group_name


CLIP_TINTS = (0x38E0904A, 0x3850C060)  # ImGui ABGR: blue, green, at 22 % opacity
DIALOG_TOOLS = ("zenity", "kdialog", "matedialog", "qarma")  # what portable_file_dialogs runs on Linux


class EditorApp:
    """The GUI around one session: views, panels, shortcuts, and probes for GUI tests."""

    def __init__(self, session: Session):
        self.session = session
        self.ctx = None
        self.renderer = None
        self.scenes = None
        self.main = None          # FrameRenderer of the main view
        self.grid = None          # FrameRenderer of the component grid
        self.main_size = None     # pixel sizes the panels had on the previous frame
        self.grid_size = None
        self.main_views_drawn: list = []
        self.frames = 0
        self.fps_times: list[float] = []
        self.slider_before = None
        self.open_path = ""
        self.save_path = ""
        self.export_path = ""
        self.project_path = ""
        self.copy_path = ""
        self.copy_component = 1
        self.copy_gain = 1.0
        self.merge_ticked: set[int] = set()  # shown components ticked for a merge
        self.merge_weights = ""
        self.pending_decomposition = None  # Decomposition settings edited before Re-decompose
        self.camera_delta = [0.0, 0.0, 1.0]   # yaw, pitch, zoom of the main view
        self.probe: dict = {}      # filled on the GL thread each frame, read by GUI tests
        self.recovery_offered = recovery_path().exists()
        self.draw_views = True     # off only to measure the GUI's own cost (benchmarks)
        self.video = None          # a running VideoExport
        self.dropped: list[str] = []  # paths dropped on the window, opened on the next frame
        self.dialog = None            # an open system file dialog (portable_file_dialogs)

    # ----- GL -----------------------------------------------------------------------------------
    def post_init(self) -> None:
        from rtedit.render.context import attach_context
        from rtedit.render.renderer import Renderer
        from rtedit.app.scenes import EditorScenes
        self.ctx = attach_context()
        self.renderer = Renderer(self.ctx)
        self.scenes = EditorScenes(self.ctx, self.session, self.renderer)
        self._accept_drops()

    def _accept_drops(self) -> None:
        """Files dropped on the window open through the same loader as the command line.

        imgui-bundle links GLFW dynamically and points the ``glfw`` package at
        that library, so the callback lands on hello_imgui's own window.
        """
        import glfw
        from imgui_bundle import glfw_utils
        glfw.set_drop_callback(glfw_utils.glfw_window_hello_imgui(), lambda _window, paths: self.dropped.extend(paths))

    def close(self) -> None:
        """Before the window closes: no dialog left behind, the session closed cleanly."""
        if self.dialog is not None:
            self.dialog.kill()
        self.session.close()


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

    # ----- frame ----------------------------------------------------------------------------------
    def pre_new_frame(self) -> None:
        s = self.session
        if self.dropped:
            paths, self.dropped = self.dropped, []
            self.session.open(paths)
        self._poll_dialog()
        s.poll()
        from imgui_bundle import imgui
        dt = imgui.get_io().delta_time if self.frames else 0.0
        pb = s.playback
        duration = self.duration()
        if pb.playing and duration > 0:
            pb.time += dt * s.settings.playback.speed
            start, end = self.loop_span()
            if pb.time > end:
                pb.time = start + (pb.time - start) % max(end - start, 1e-6) if pb.loop else end
                pb.playing = pb.playing and pb.loop
            if pb.animate_amount and s.state.transfer is not None:
                lam = 0.5 - 0.5 * np.cos(2 * np.pi * pb.time / max(duration, 1e-6))
                s.state = s.state.with_amount(lam)
        self.frames += 1
        self.fps_times.append(time.perf_counter())
        self.fps_times = self.fps_times[-60:]
        self.render_views()

    def loop_span(self) -> tuple[float, float]:
        """Seconds the playhead loops over: the settings' loop range, or the whole result."""
        loop, duration = self.session.settings.playback.loop, self.duration()
        if loop is None or self.session.results.model is None:
            return 0.0, duration
        fps = self.session.results.model.data_.fps
        return min(loop[0] / fps, duration), min((loop[1] - 1) / fps, duration)

    def duration(self) -> float:
        s = self.session
        if s.results.model is not None:
            a0, a1 = s.results.model.data_.frame_ranges[0]
            return (a1 - a0 - 1) / s.results.model.data_.fps
        if s.motions:
            return s.motions[0].duration
        return 0.0

    def fps(self) -> float:
        t = self.fps_times
        return (len(t) - 1) / (t[-1] - t[0]) if len(t) > 2 and t[-1] > t[0] else 0.0

    # ----- panels ---------------------------------------------------------------------------------
    def render_views(self) -> None:
        """Draw every 3-D view offscreen, together, before ImGui starts its frame.

        With software GL on X a framebuffer switch in the middle of ImGui's
        frame forces the window's pending work through; drawing all views in
        one batch here keeps that to one switch per frame. Sizes come from
        the panels of the previous frame, so a change still shows on the next frame.
        """
        if self.ctx is None or not self.draw_views:
            return
        s = self.session
        main_size, grid_size = self.main_size, self.grid_size
        if main_size is not None:
            fr = self._target("main", main_size)
            self.scenes.update(fr.size, self.grid.size if self.grid else (640, 360))
            views = self.scenes.main_views(fr.size)
            if views:
                from rtedit.render.camera import Camera
                cam = self.scenes.main_camera
                views[0].camera = Camera(cam.target, cam.distance * self.camera_delta[2],
                                         cam.yaw + self.camera_delta[0],
                                         float(np.clip(cam.pitch + self.camera_delta[1], -80, 80)), cam.fov)
                fr.draw(views, s.playback.time)
                fr.target.resolve()
                self._probe_main(fr, views)
            self.main_views_drawn = views
        if grid_size is not None and s.results.model is not None:
            fr = self._target("grid", grid_size)
            self.scenes.update(self.main.size if self.main else (640, 360), fr.size)
            if self.scenes.grid:
                fr.draw(self.scenes.grid, s.playback.time)
                fr.target.resolve()
        self._restore_gl()

    def main_view(self) -> None:
        from imgui_bundle import imgui
        avail = imgui.get_content_region_avail()
        self.main_size = (avail.x, max(avail.y - 24, 64))
        s = self.session
        views = self.main_views_drawn
        status = "no motion open" if not views else (
            "result: processed (what Export writes)" if s.processed_is_current else
            "result: PREVIEW, unprocessed (post-processing is running)" if s.working else "result: preview")
        imgui.text(f"{status}   {self.fps():5.1f} fps" + (f"   {s.busy}..." if s.busy else ""))
        if not views or self.main is None or not self.draw_views:
            return
        origin = imgui.get_cursor_screen_pos()
        self._show(self.main)
        if imgui.is_item_hovered():
            io = imgui.get_io()
            if imgui.is_mouse_dragging(imgui.MouseButton_.left):
                self.camera_delta[0] -= io.mouse_delta.x * 0.3
                self.camera_delta[1] += io.mouse_delta.y * 0.3
            if io.mouse_wheel:
                self.camera_delta[2] *= 0.9 ** io.mouse_wheel
        self._labels(views, origin)

    def _labels(self, views, origin) -> None:
        """Character labels over the main view, at the projected top of each character."""
        from imgui_bundle import imgui

        from rtedit.render.compose import label_places
        draw = imgui.get_window_draw_list()
        tracks = [tr for tr in views[0].tracks if tr.layer.label]
        widths = [imgui.calc_text_size(tr.layer.label).x for tr in tracks]
        for tr, (x, y) in zip(tracks, label_places(views[0], tracks, widths, imgui.get_text_line_height() + 2)):
            draw.add_text(imgui.ImVec2(origin.x + x, origin.y + y), 0xFFEEEEEE, tr.layer.label)

    def _restore_gl(self) -> None:
        """Give the window's framebuffer and state back to ImGui after an offscreen draw."""
        self.ctx.screen.use()
        self.ctx.disable(self.renderer.moderngl.DEPTH_TEST)

    def _show(self, fr) -> None:
        from imgui_bundle import imgui
        imgui.image(imgui.ImTextureRef(fr.target.texture.glo), imgui.ImVec2(*fr.size),
                    imgui.ImVec2(0, 1), imgui.ImVec2(1, 0))

    def _probe_main(self, fr, views) -> None:
        """GL-thread read-backs for GUI tests (the test thread cannot make GL calls)."""
        if not self.probe.get("enabled"):
            return
        fr.target.resolved.use()
        img = np.frombuffer(fr.target.resolved.read(components=3, alignment=1), np.uint8)
        self.probe["main_pixels"] = img.reshape(fr.size[1], fr.size[0], 3)[::-1].copy()
        self.probe["frame"] = self.frames
        preview = self.scenes.preview
        if preview is not None:
            t = min(self.session.playback.time * preview.fps, preview.n_frames - 1)
            preview.set_frame(t)
            self.probe["preview_gpu"] = self.renderer.capture(preview.layer.recon)
            self.probe["preview_cpu"] = preview.positions_at(t)
            self.probe["screen_result"] = views[0].camera_now.project(self.probe["preview_gpu"], *fr.size)

    def grid_view(self) -> None:
        from imgui_bundle import imgui
        avail = imgui.get_content_region_avail()
        self.grid_size = (avail.x, avail.y)
        s = self.session
        if s.results.model is None:
            imgui.text("decomposing..." if s.working else "open a motion to see its components")
            return
        if not self.scenes.grid or self.grid is None:
            imgui.text("the grid shows point-based models (points or markers)")
            return
        if not self.draw_views:
            return
        origin = imgui.get_cursor_screen_pos()
        self._show(self.grid)
        draw = imgui.get_window_draw_list()
        for cell, v in enumerate(self.scenes.grid):
            colour = 0xFF40C8FF if cell == s.selected else 0xFFE6E4E1
            draw.add_text(imgui.ImVec2(origin.x + v.viewport[0] + 6, origin.y + v.viewport[1] + 4), colour, v.title)
        if imgui.is_item_hovered():
            mouse = imgui.get_io().mouse_pos
            x, y = mouse.x - origin.x, mouse.y - origin.y
            groups = self.scenes.groups.components
            for cell, v in enumerate(self.scenes.grid):
                vx, vy, vw, vh = v.viewport
                if vx <= x < vx + vw and vy <= y < vy + vh:
                    if cell < len(groups):
                        members = groups[cell]
                        score = "" if s.results.scores is None else \
                            f", style score {max(s.results.scores[i] for i in members):.2f}"
                        share = 100 * s.results.model.explained_variance_[members].sum()
                        imgui.set_tooltip(f"component {group_name(members)}: {share:.1f} % of the variance{score}"
                                          "\nclick to select")
                        if imgui.is_mouse_clicked(imgui.MouseButton_.left):
                            s.selected = cell
                    else:
                        imgui.set_tooltip("reconstruction from all components")

    def weights_panel(self) -> None:
        from imgui_bundle import imgui
        s = self.session
        k = len(s.state.weights)
        if not k:
            imgui.text("no decomposition yet")
            return
        suggested = s.suggested_components()
        selected = self._selected_members()
        for i in range(k):
            imgui.push_id(f"c{i}")
            mark = "  (style)" if i in suggested else ""
            sel = " <" if i in selected else ""
            imgui.text(f"component {i + 1}{mark}{sel}")
            w = list(s.state.weights)
            o = list(s.state.offsets)
            imgui.set_next_item_width(160)
            changed, w[i] = imgui.slider_float(f"scale {i + 1}", w[i], 0.0, 2.0)
            self._slider_edit(changed, weights=w)
            imgui.same_line()
            imgui.set_next_item_width(160)
            changed, o[i] = imgui.slider_float(f"offset {i + 1}", o[i], -3.0, 3.0)
            self._slider_edit(changed, offsets=o)
            imgui.same_line()
            if imgui.button(f"mute {i + 1}"):
                s.set_weight(i, 0.0 if s.state.weights[i] != 0.0 else 1.0)
            imgui.same_line()
            if imgui.button(f"solo {i + 1}"):
                s.apply(replace(s.state, weights=tuple(1.0 if j == i else 0.0 for j in range(k))))
            imgui.same_line()
            if imgui.button(f"reset {i + 1}"):
                w2, o2 = list(s.state.weights), list(s.state.offsets)
                w2[i], o2[i] = 1.0, 0.0
                s.apply(replace(s.state, weights=tuple(w2), offsets=tuple(o2)))
            imgui.pop_id()

    def _selected_members(self) -> list[int]:
        """Model components of the selected grid cell (several after a merge)."""
        groups = self.scenes.groups.components if self.scenes and self.scenes.groups else []
        sel = self.session.selected
        return groups[sel] if sel is not None and sel < len(groups) else []

    def _slider_edit(self, changed: bool, **values) -> None:
        from imgui_bundle import imgui
        s = self.session
        if imgui.is_item_activated():
            self.slider_before = s.state
        if changed:
            if self.slider_before is None:
                self.slider_before = s.state
            s.set_live(**values)
        if imgui.is_item_deactivated_after_edit() and self.slider_before is not None:
            s.commit(self.slider_before)
            self.slider_before = None

    def timeline_panel(self) -> None:
        from imgui_bundle import imgui
        s = self.session
        pb = s.playback
        duration = self.duration()
        fps = s.results.model.data_.fps if s.results.model is not None else (s.motions[0].fps if s.motions else 30)
        n = frame_count(duration, fps)
        if imgui.button("pause" if pb.playing else "play"):
            pb.playing = not pb.playing
        imgui.same_line()
        if imgui.button("<"):
            self.step(-1)
        imgui.same_line()
        if imgui.button(">"):
            self.step(1)
        imgui.same_line()
        _, pb.loop = imgui.checkbox("loop", pb.loop)
        imgui.same_line()
        imgui.set_next_item_width(120)
        changed, speed = imgui.slider_float("speed", s.settings.playback.speed, 0.1, 2.0)
        if changed:
            s.set_settings(replace(s.settings, playback=replace(s.settings.playback, speed=float(speed))),
                           record_undo=False)
        imgui.same_line()
        imgui.text(f"frame {int(round(pb.time * fps))} / {max(n - 1, 0)}   {pb.time:6.2f} s")
        imgui.set_next_item_width(-1)
        changed, frame = imgui.slider_int("##frame", int(round(pb.time * fps)), 0, max(n - 1, 0))
        if changed:
            pb.time = frame / fps
            pb.playing = False
        if s.range is not None and n > 1:  # the frame range ranged edits act on, over the base clip
            lo, hi = imgui.get_item_rect_min(), imgui.get_item_rect_max()
            a, b = (min(max(f, 0), n - 1) / (n - 1) for f in s.range)
            imgui.get_window_draw_list().add_rect_filled(imgui.ImVec2(lo.x + a * (hi.x - lo.x), lo.y),
                                                         imgui.ImVec2(lo.x + b * (hi.x - lo.x), hi.y), 0x5030C0FF)

    def step(self, frames: int) -> None:
        s = self.session
        fps = s.results.model.data_.fps if s.results.model is not None else 30.0
        s.playback.playing = False
        s.playback.time = float(np.clip(s.playback.time + frames / fps, 0, self.duration()))

    def curves_panel(self) -> None:
        from imgui_bundle import imgui, implot
        s = self.session
        model = s.results.model
        if model is None:
            return
        u = model.sources_
        avail = imgui.get_content_region_avail()
        if implot.begin_plot("components u_i(t)", imgui.ImVec2(avail.x, max(avail.y - 28, 80))):
            implot.setup_axes("frame", "u")
            implot.setup_legend(implot.Location_.east, implot.LegendFlags_.outside.value)
            self._shade_clips(implot, model.data_)
            for i in range(u.shape[1]):
                implot.plot_line(f"u{i + 1}", np.ascontiguousarray(u[:, i]))
            frame = s.playback.time * model.data_.fps
            implot.plot_inf_lines("playhead", np.array([frame]))
            if s.range is not None:
                a, b = s.range
                ch_a, a, *_ = _drag_x(implot, 1, float(a))
                ch_b, b, *_ = _drag_x(implot, 2, float(b))
                if ch_a or ch_b:
                    lo, hi = sorted((int(round(a)), int(round(b))))
                    s.range = (max(0, lo), max(lo + 1, hi))
            implot.end_plot()
        use, _ = imgui.checkbox("limit edits to a frame range (drag the two lines)", s.range is not None)
        if use and s.range is None:
            a0, a1 = model.data_.frame_ranges[0]
            s.range = (a0 + (a1 - a0) // 4, a0 + 3 * (a1 - a0) // 4)
        elif not use and imgui.is_item_clicked():
            s.range = None
        if s.range is not None:
            imgui.same_line()
            imgui.text(f"{s.range[0]}:{s.range[1]}")

    def _shade_clips(self, implot, fd) -> None:
        """The joined clips' frame ranges as tinted bands behind the curves, named (the paper's Fig. 3)."""
        from imgui_bundle import imgui
        limits = implot.get_plot_limits()
        implot.push_plot_clip_rect()
        draw = implot.get_plot_draw_list()
        bands = []
        for c, (a, b) in enumerate(fd.frame_ranges):
            top_left = implot.plot_to_pixels(float(a), limits.y.max)
            bottom_right = implot.plot_to_pixels(float(b), limits.y.min)
            draw.add_rect_filled(top_left, bottom_right, CLIP_TINTS[c % len(CLIP_TINTS)])
            draw.add_text(imgui.ImVec2(top_left.x + 4, top_left.y + 2), 0xFFD0D0D0, f"{fd.names[c]} {a}:{b}")
            bands.append((top_left.x, top_left.y, bottom_right.x, bottom_right.y))
        implot.pop_plot_clip_rect()
        self.probe["clip_bands"] = bands

    def transfer_panel(self) -> None:
        from imgui_bundle import imgui
        s = self.session
        model = s.results.model
        if model is None and s.working:
            imgui.text("decomposing...")
            return
        if model is None or len(model.data_.frame_ranges) < 2:
            imgui.text_wrapped("Open two motions (A, the base, and B, the style) to transfer style from B onto A.")
            return
        spec = s.state.transfer or TransferSpec()
        imgui.text(f"direction: style of B ({s.names[1]}) onto A ({s.names[0]})")
        imgui.same_line()
        if imgui.button("Swap A and B"):
            self._guard(s.swap_inputs)
            return
        comps = spec.components if spec.components != "auto" else s.suggested_components()
        imgui.text("style component(s):")
        new = list(comps)
        for i in range(model.n_components_):
            imgui.same_line()
            score = s.results.scores[i] if s.results.scores is not None else 0.0
            on, _ = imgui.checkbox(f"{i + 1}##style", i in comps)
            if imgui.is_item_hovered():
                imgui.set_tooltip(f"style score {score:.2f}")
            if on != (i in comps):
                new = [c for c in new if c != i] if not on else sorted(set(new) | {i})
        from rtedit.edit.align import dof_choices
        choices = dof_choices(model.data_.clips[0].motion)
        imgui.set_next_item_width(220)
        if imgui.begin_combo("time-warp DOF", spec.align_dof):
            for c in choices:
                if imgui.selectable(c, c == spec.align_dof)[0]:
                    spec = replace(spec, align_dof=c)
            imgui.end_combo()
        if imgui.radio_button("base timing", spec.timing == "base"):
            spec = replace(spec, timing="base")
        imgui.same_line()
        if imgui.radio_button("style timing", spec.timing == "style"):
            spec = replace(spec, timing="style")
        post = s.settings.post
        ch1, f = imgui.checkbox("low-pass filter", post.filter)
        imgui.same_line()
        imgui.set_next_item_width(100)
        ch2, cutoff = imgui.slider_float("cutoff Hz", post.cutoff, 1.0, 20.0)
        ch3, bl = imgui.checkbox("restore bone lengths", post.bone_lengths)
        imgui.same_line()
        ch4, ik = imgui.checkbox("foot clean-up (IK)", post.foot_ik)
        frames = s.range if s.range is not None else None
        candidate = replace(spec, components=tuple(new) if new else "auto", frames=frames)
        new_post = PostOptions(f, cutoff, bl, ik)
        if new_post != post:
            s.set_settings(replace(s.settings, post=new_post))
        if s.state.transfer is None:
            if imgui.button("Transfer style B -> A"):
                s.set_transfer(candidate)
        else:
            if candidate != s.state.transfer and not imgui.is_any_item_active():
                s.set_transfer(candidate)
            if imgui.button("Remove transfer"):
                s.set_transfer(None)
        imgui.separator()
        imgui.set_next_item_width(240)
        changed, lam = imgui.slider_float("lambda (original -> stylised)", s.state.amount, 0.0, 1.0)
        if imgui.is_item_activated():
            self.slider_before = s.state
        if changed:
            s.state = s.state.with_amount(lam)
        if imgui.is_item_deactivated_after_edit() and self.slider_before is not None:
            s.commit(self.slider_before)
            self.slider_before = None
        imgui.same_line()
        _, s.playback.animate_amount = imgui.checkbox("animate", s.playback.animate_amount)
        if s.results.transfer is not None:
            fig = s.results.transfer.figures
            imgui.text(f"trunk lean {fig['base']['trunk_lean']:.1f} -> {fig['result']['trunk_lean']:.1f} deg "
                       f"(B {fig['style']['trunk_lean']:.1f}); knee {fig['base']['knee_flexion']:.1f} -> "
                       f"{fig['result']['knee_flexion']:.1f} (B {fig['style']['knee_flexion']:.1f})")

    def stack_panel(self) -> None:
        from imgui_bundle import imgui
        s = self.session
        if imgui.button("Undo"):
            s.undo()
        imgui.same_line()
        if imgui.button("Redo"):
            s.redo()
        imgui.same_line()
        imgui.text(f"{len(s.undo_stack)} undo, {len(s.redo_stack)} redo")
        records = s.state.edit_records()
        if not records and s.state.transfer is None:
            imgui.text("no edits: the result is the input")
        for r in records:
            d = r.to_dict()
            comp = f" component {d['component'] + 1}" if "component" in d else ""
            comp += f" components {group_name(d['components'])}" if "components" in d else ""
            rest = ", ".join(f"{k} {v}" for k, v in d.items()
                             if k not in ("op", "component", "components") and v is not None)
            imgui.bullet_text(f"{d['op']}{comp}" + (f": {rest}" if rest else ""))
        if s.state.transfer is not None:
            t = s.state.transfer
            comps = t.components if t.components == "auto" else ",".join(str(c + 1) for c in t.components)
            imgui.bullet_text(f"transfer B -> A: components {comps}, {t.align_dof}, {t.timing} timing, "
                              f"lambda {s.state.amount:.2f}")
        imgui.separator()
        self._merge_controls()
        sel = s.selected
        if sel is not None and s.range is not None:
            from rtedit.edit.operations import Replace, Scale
            a, b = s.range
            name = group_name(self._selected_members())
            if imgui.button(f"zero component {name} in {a}:{b}"):
                s.push_record(Scale(sel, 0.0, (a, b)))
            imgui.same_line()
            if imgui.button(f"copy {a}:{b} of component {name} to the playhead"):
                fps = s.results.model.data_.fps
                s.push_record(Replace(sel, (a, b), int(s.playback.time * fps)))
        elif sel is None:
            imgui.text_disabled("click a cell of the component grid to select a component")
        imgui.separator()
        imgui.set_next_item_width(-160)
        _, self.project_path = imgui.input_text("##projectmotion", self.project_path)
        imgui.same_line()
        if imgui.button("Project into model"):
            s.project_file(self.project_path.strip())
        imgui.set_next_item_width(-160)
        _, self.copy_path = imgui.input_text("##copymodel", self.copy_path)
        imgui.same_line()
        imgui.set_next_item_width(60)
        _, self.copy_component = imgui.input_int("##copycomp", self.copy_component, 0)
        imgui.same_line()
        if imgui.button("Copy and add"):
            self._copy_add()
        imgui.text_disabled("copy and add: another model (.npz), its component number")
        imgui.separator()
        pending = self.pending_decomposition or s.settings.decomposition
        k = pending.n_components or (s.results.model.n_components_ if s.results.model is not None else 5)
        imgui.set_next_item_width(120)
        _, k = imgui.slider_int("components", k, 1, 12)
        imgui.same_line()
        imgui.set_next_item_width(100)
        _, seed = imgui.input_int("seed", pending.seed)
        imgui.same_line()
        imgui.set_next_item_width(120)
        representation = pending.representation
        if imgui.begin_combo("representation", representation):
            for name in REPRESENTATIONS:
                if imgui.selectable(name, name == representation)[0]:
                    representation = name
            imgui.end_combo()
        if imgui.is_item_hovered():
            imgui.set_tooltip("points: live GPU preview and component grid; rotation representations show the "
                              "processed result only")
        self.pending_decomposition = replace(pending, n_components=k, seed=seed, representation=representation)
        imgui.same_line()
        if imgui.button("Re-decompose"):
            s.redecompose(self.pending_decomposition)
            self.pending_decomposition = None

    def _merge_controls(self) -> None:
        """Tick shown components, optionally give their weights, merge them into one (5.1.2)."""
        from imgui_bundle import imgui
        groups = self.scenes.groups.components if self.scenes and self.scenes.groups else []
        imgui.text("merge")
        for shown, members in enumerate(groups):
            imgui.same_line()
            ticked, on = imgui.checkbox(f"{group_name(members)}##merge{shown}", shown in self.merge_ticked)
            if ticked:
                self.merge_ticked = (self.merge_ticked | {shown}) if on else (self.merge_ticked - {shown})
        imgui.same_line()
        imgui.set_next_item_width(90)
        _, self.merge_weights = imgui.input_text_with_hint("##mergeweights", "weights", self.merge_weights)
        imgui.same_line()
        if imgui.button("Merge ticked"):
            self._guard(self._merge)

    def _merge(self) -> None:
        from rtedit.edit.operations import Merge
        comps = tuple(sorted(self.merge_ticked))
        if len(comps) < 2:
            raise RteditError("tick two or more components to merge")
        text = self.merge_weights.replace(",", " ").split()
        try:
            weights = tuple(float(w) for w in text) if text else None
        except ValueError:
            raise RteditError(f"merge weights must be numbers, one per ticked component, not {self.merge_weights!r}")
        record = Merge(comps, weights)
        self.session.edited(replace(self.session.state, records=self.session.state.records + (record,)))
        self.session.push_record(record)
        self.merge_ticked = set()
        self.session.selected = comps[0]

    def file_panel(self) -> None:
        from imgui_bundle import imgui
        s = self.session
        imgui.set_next_item_width(-120)
        _, self.open_path = imgui.input_text("##open", self.open_path)
        imgui.same_line()
        if imgui.button("Open files"):
            paths = [p for p in self.open_path.replace(";", ",").split(",") if p.strip()]
            self.session.open([p.strip() for p in paths])
        if self.dialog is None:
            if imgui.button("Browse..."):
                self._dialog_open()
        else:
            imgui.text_disabled("the file dialog is open")
            imgui.same_line()
            if imgui.button("Close the dialog"):
                self.dialog.kill()
        imgui.separator()
        imgui.set_next_item_width(-120)
        _, self.save_path = imgui.input_text("##project", self.save_path)
        imgui.same_line()
        if imgui.button("Save project"):
            self._guard(lambda: s.save_project(self.save_path))
        imgui.same_line()
        if imgui.button("Load project"):
            s.load_project(self.save_path)
        imgui.set_next_item_width(-120)
        _, self.export_path = imgui.input_text("##export", self.export_path)
        imgui.same_line()
        if imgui.button("Export"):
            self._export()
        imgui.text_disabled("export: .bvh or .npz (the result), .png (the main view), .mp4 or .gif (video)")
        if self.video is not None:
            v = self.video
            if v.done:
                if v.error:
                    s.report(v.error)
                else:
                    s.messages.append(f"video written to {v.out}")
                self.video = None
            else:
                imgui.progress_bar(v.progress, imgui.ImVec2(-80, 0), f"{v.done_frames}/{v.total} frames")
                imgui.same_line()
                if imgui.button("Cancel"):
                    v.cancel()
                else:
                    v.step()
                    self._restore_gl()
        for m in s.messages[-3:]:
            imgui.text_disabled(m)

    def _export(self) -> None:
        s = self.session
        path = self.export_path
        if path.lower().endswith((".mp4", ".gif")):
            self._guard(self._start_video)
        elif path.lower().endswith(".png") and self.main is not None:
            from rtedit.render.encode import write_png
            img = self.main.target.read()
            self._guard(lambda: write_png(img, path, inputs=tuple(s.paths)))
        else:
            self._guard(lambda: s.export(path))

    def _copy_add(self) -> None:
        """Add a component of another model (5.1.5), checked before it enters the edit stack."""
        from rtedit.decompose.model_file import load_model
        from rtedit.edit.operations import CopyAdd
        s = self.session
        path, comp = self.copy_path.strip(), self.copy_component - 1
        try:
            other = load_model(path)
        except RteditError as e:
            s.report(str(e))
            return
        if s.results.model is None or other.mixing_.shape[0] != s.results.model.mixing_.shape[0]:
            s.report(f"{path}: its motion has other dims than the open model's")
        elif not 0 <= comp < other.n_components_:
            s.report(f"{path}: the model has no component {comp + 1} (it has {other.n_components_})")
        else:
            fr = s.range
            s.push_record(CopyAdd(str(Path(path).resolve()), comp, float(self.copy_gain), fr))

    def _start_video(self) -> None:
        from rtedit.app.video_export import VideoExport
        s = self.session
        s.wait()
        if s.results.processed is None:
            raise RteditError("nothing to export yet")
        items = [m for m in s.motions[:2] if hasattr(m, "skeleton")] + [s.results.processed]
        labels = [f"{'AB'[i]}: {n}" for i, n in enumerate(s.names[:len(items) - 1])] + ["result"]
        self.video = VideoExport(self.ctx, self.renderer, items, labels, self.export_path, inputs=tuple(s.paths))

    def guarded(self, where: str, fn):
        """``fn`` for a GUI callback: an error is shown in the Errors panel, never closes the editor."""
        def call():
            try:
                fn()
            except Exception as e:
                message = f"{where}: {type(e).__name__}: {e}" if not isinstance(e, RteditError) else str(e)
                if not self.session.errors or self.session.errors[-1] != message:
                    self.session.report(message)
        return call

    def _guard(self, fn) -> None:
        try:
            fn()
        except (RteditError, ValueError) as e:
            self.session.report(str(e))

    def _dialog_open(self) -> None:
        """Open the system's file dialog; it runs beside the editor, which keeps playing."""
        import shutil
        import sys
        if self.dialog is not None:
            return
        if sys.platform.startswith("linux") and not any(shutil.which(t) for t in DIALOG_TOOLS):
            self.session.report("no file dialog on this system (install zenity or kdialog); "
                                "type the path, or drop the file on the window")
            return
        from imgui_bundle import portable_file_dialogs as pfd
        self.dialog = pfd.open_file("Open motion", str(Path.cwd()),
                                    ["Motion files and projects", "*.bvh *.npz *.c3d *.trc *.json", "All files", "*"],
                                    pfd.opt.multiselect)

    def _poll_dialog(self) -> None:
        if self.dialog is not None and self.dialog.ready(0):
            paths, self.dialog = list(self.dialog.result()), None
            if paths:  # empty when cancelled
                self.session.open(paths)

    def errors_panel(self) -> None:
        from imgui_bundle import imgui
        s = self.session
        if self.recovery_offered:
            imgui.text_colored(imgui.ImVec4(1, 0.8, 0.3, 1), "rtedit did not close cleanly last time.")
            if imgui.button("Recover the unsaved project"):
                self.recovery_offered = False
                s.load_project(str(recovery_path()))
            imgui.same_line()
            if imgui.button("Discard"):
                self.recovery_offered = False
                recovery_path().unlink(missing_ok=True)
        if not s.errors:
            imgui.text_disabled("no errors")
            return
        for e in s.errors[-8:]:
            imgui.text_colored(imgui.ImVec4(1, 0.45, 0.4, 1), e)
        if imgui.button("Clear"):
            s.errors.clear()

    def shortcuts(self) -> None:
        from imgui_bundle import imgui
        io = imgui.get_io()
        if io.want_text_input:
            return
        s = self.session
        if imgui.is_key_pressed(imgui.Key.space, False):
            s.playback.playing = not s.playback.playing
        if imgui.is_key_pressed(imgui.Key.left_arrow):
            self.step(-1)
        if imgui.is_key_pressed(imgui.Key.right_arrow):
            self.step(1)
        if imgui.is_key_pressed(imgui.Key.home, False):
            s.playback.time = 0.0
        if imgui.is_key_pressed(imgui.Key.end, False):
            s.playback.time = self.duration()
        if io.key_ctrl and imgui.is_key_pressed(imgui.Key.z, False):
            s.redo() if io.key_shift else s.undo()

    def gui(self) -> None:
        _clear_in_window_colour()
        self.shortcuts()


def _drag_x(implot, ident: int, x: float):
    from imgui_bundle import imgui
    out = implot.drag_line_x(ident, x, imgui.ImVec4(1, 0.8, 0.2, 1), 2.0)
    if isinstance(out, tuple):
        return (out[0], out[1])
    return (False, x)


def _docked_without_background(label: str, fn):
    """``fn`` for a dockable window that has no background of its own while docked.

    Docked windows tile the screen without overlapping, so the window clear (in
    the theme's window colour, see :func:`_clear_in_window_colour`) is their
    background: on a software rasteriser the backgrounds cost a third of a frame.
    Floating windows keep theirs.
    """
    def call():
        from imgui_bundle import hello_imgui, imgui
        fn()
        flags = imgui.WindowFlags_.no_background.value if imgui.is_window_docked() else 0
        hello_imgui.get_runner_params().docking_params.dockable_window_of_name(label).imgui_window_flags = flags
    return call


def _clear_in_window_colour() -> None:
    from imgui_bundle import hello_imgui, imgui
    c = imgui.get_style().color_(imgui.Col_.window_bg)
    hello_imgui.get_runner_params().imgui_window_params.background_color = imgui.ImVec4(c.x, c.y, c.z, 1.0)


def runner_params(app: EditorApp, *, size=(1600, 960), title: str = "rtedit"):
    from imgui_bundle import hello_imgui, imgui
    params = hello_imgui.RunnerParams()
    params.app_window_params.window_title = title
    params.app_window_params.window_geometry.size = size
    params.imgui_window_params.default_imgui_window_type = \
        hello_imgui.DefaultImGuiWindowType.provide_full_screen_dock_space
    params.imgui_window_params.enable_viewports = False
    params.ini_folder_type = hello_imgui.IniFolderType.absolute_path
    params.ini_filename = str(state_folder() / "layout.ini")
    params.fps_idling.enable_idling = False
    # No pass-through central node: that would paint the whole dock space in the window colour.
    params.docking_params.main_dock_space_node_flags = imgui.DockNodeFlags_.none.value
    # The window holds only the interface (the 3-D views are antialiased in their own
    # targets): a multisampled window multiplies every UI fill on a software rasteriser.
    params.renderer_backend_options.open_gl_options.anti_aliasing_samples = 0
    params.callbacks.post_init = app.post_init
    params.callbacks.pre_new_frame = app.guarded("frame", app.pre_new_frame)
    params.callbacks.show_gui = app.gui
    params.callbacks.before_exit = app.close

    def split(initial, new, direction, ratio):
        return hello_imgui.DockingSplit(initial, new, direction, ratio)

    params.docking_params.docking_splits = [
        split("MainDockSpace", "BottomSpace", imgui.Dir.down, 0.30),
        split("MainDockSpace", "RightSpace", imgui.Dir.right, 0.34),
        split("RightSpace", "RightBottom", imgui.Dir.down, 0.50),
        split("MainDockSpace", "GridSpace", imgui.Dir.right, 0.45),
    ]

    def window(label, space, fn):
        return hello_imgui.DockableWindow(label, space, _docked_without_background(label, app.guarded(label, fn)))

    params.docking_params.dockable_windows = [
        window("Main view", "MainDockSpace", app.main_view),
        window("Components", "GridSpace", app.grid_view),
        window("Weights", "RightSpace", app.weights_panel),
        window("Edits", "RightBottom", app.stack_panel),
        window("File", "RightBottom", app.file_panel),
        window("Transfer", "RightBottom", app.transfer_panel),
        window("Errors", "BottomSpace", app.errors_panel),
        window("Curves", "BottomSpace", app.curves_panel),
        window("Timeline", "BottomSpace", app.timeline_panel),
    ]
    return params


def run(session: Session, *, test=None, size=(1600, 960)) -> EditorApp:
    """Open the editor window on ``session`` (blocks until it closes).

    Parameters
    ----------
    test : callable(test_context, app), optional
        An ImGui Test Engine test, queued once the window is up; it runs off
        the GL thread and reads what the GUI thread left in ``app.probe``.
    """
    from imgui_bundle import hello_imgui, imgui, immapp
    app = EditorApp(session)
    params = runner_params(app, size=size)
    if test is not None:
        params.use_imgui_test_engine = True
        app.probe["enabled"] = True
        queued = {"done": False}

        def register():
            engine = hello_imgui.get_imgui_test_engine()
            t = imgui.test_engine.register_test(engine, "rtedit", "scenario")
            t.test_func = lambda ctx: test(ctx, app)

        base_pre = params.callbacks.pre_new_frame

        def pre():
            base_pre()
            if not queued["done"] and app.frames > 5:
                queued["done"] = True
                imgui.test_engine.queue_tests(hello_imgui.get_imgui_test_engine(), imgui.test_engine.TestGroup.tests)

        def read_screen():  # on the GL thread, for tests that look at the whole window
            if app.probe.get("want_screen"):
                w, h = app.ctx.screen.size
                data = np.frombuffer(app.ctx.screen.read(components=3, alignment=1), np.uint8)
                app.probe["screen"] = data.reshape(h, w, 3)[::-1].copy()

        params.callbacks.register_tests = register
        params.callbacks.pre_new_frame = pre
        params.callbacks.before_swap = read_screen
    addons = immapp.AddOnsParams()
    addons.with_implot = True
    immapp.run(params, addons)
    return app
