"""The editor's window: hello_imgui parameters, the docking layout and the frame loop.

The app owns the window; the ModernGL renderer draws the 3-D views into
offscreen targets shown as ImGui images (:mod:`rtedit.app.views`). Panels
are functions of the session and the interface state (:mod:`rtedit.app.panels`).
Work that advances every frame (the worker's results, a video export, the
file dialog, dropped files, the playhead) advances here, whichever panel is
in front. The dock layout is remembered in ``$XDG_STATE_HOME/rtedit``.
"""

from __future__ import annotations

import time

import numpy as np

from rtedit.app import actions, chrome
from rtedit.app.panels import (analysis, components, curves, edits, errors, face, file, main_view, timeline,
                               transfer, weights)
from rtedit.app.session import Session, state_folder
from rtedit.app.ui_state import UiState
from rtedit.errors import RteditError

PANELS = (  # (window label, dock space, panel)
    ("Main view", "MainDockSpace", main_view.draw),
    ("Components", "GridSpace", components.draw),
    ("Analysis", "AnalysisSpace", analysis.draw),
    ("Weights", "RightSpace", weights.draw),
    ("Edits", "RightBottom", edits.draw),
    ("File", "RightBottom", file.draw),
    ("Transfer", "RightBottom", transfer.draw),
    ("Face", "RightBottom", face.draw),
    ("Errors###Errors", "BottomSpace", errors.draw),  # "###": the id stays when the badge changes the label
    ("Curves", "BottomSpace", curves.draw),
    ("Timeline", "BottomSpace", timeline.draw),
)


class EditorApp:
    """One session in a window: the interface state, the views and the frame loop."""

    def __init__(self, session: Session):
        self.session = session
        self.ui = UiState(recovery_offered=session.recovery_offer is not None)

    @property
    def views(self):
        return self.ui.views

    @property
    def frames(self) -> int:
        return self.ui.frames

    @property
    def probe(self) -> dict:
        return self.ui.probe

    def post_init(self) -> None:
        from rtedit.app.views import ViewTargets
        self.ui.views = ViewTargets(self.session, self.ui)
        self._accept_drops()

    def _accept_drops(self) -> None:
        """Files dropped on the window open through the same loader as the command line.

        imgui-bundle links GLFW dynamically and points the ``glfw`` package at
        that library, so the callback lands on hello_imgui's own window.
        """
        import glfw
        from imgui_bundle import glfw_utils
        glfw.set_drop_callback(glfw_utils.glfw_window_hello_imgui(),
                               lambda _window, paths: self.ui.dropped.extend(paths))

    def close(self) -> None:
        """Before the window closes: no dialog left behind, the session closed cleanly."""
        if self.ui.dialog is not None:
            self.ui.dialog.kill()
        if self.ui.video is not None:
            self.ui.video.cancel()
        self.session.close()

    def pre_new_frame(self) -> None:
        """Everything that advances once a frame, before the panels draw."""
        from imgui_bundle import imgui
        s, ui = self.session, self.ui
        if ui.dropped:
            paths, ui.dropped = ui.dropped, []
            actions.request_open(s, ui, paths)
        actions.poll_dialog(s, ui)
        s.poll()
        self._follow_inputs()
        actions.advance(s, ui, imgui.get_io().delta_time if ui.frames else 0.0)
        if ui.views is not None:
            ui.views.scenes.shown_amount = self._animated_amount()
        ui.frames += 1
        ui.fps_times = (ui.fps_times + [time.perf_counter()])[-60:]
        if ui.views is not None and ui.draw_views:
            ui.views.render(ui.playback.time)
        actions.advance_video(s, ui)

    def _follow_inputs(self) -> None:
        """New inputs: the selection and edit range no longer apply; select the suggested style."""
        s, ui = self.session, self.ui
        if ui.inputs_seen == id(s.state.inputs) or s.results.model is None:
            return
        ui.inputs_seen = id(s.state.inputs)
        ui.range = None
        ui.selected = s.first_selection()
        if ui.views is not None and ui.views.faces.active():  # faces: the Face panel in front
            for w in self.windows():
                if chrome.panel_name(w.label) == "Face":
                    w.focus_window_at_next_frame = True

    def _animated_amount(self) -> float | None:
        """Lambda swept over the clip while *animate* is on: shown only, never written to the edit."""
        s, pb = self.session, self.ui.playback
        if not pb.animate_amount or s.state.transfer is None:
            return None
        lam = 0.5 - 0.5 * np.cos(2 * np.pi * pb.time / max(actions.duration(s), 1e-6))
        return round(float(lam), 3)  # the preview is rebuilt when this changes: a thousand steps suffice

    def guarded(self, where: str, fn):
        """``fn`` for a GUI callback: an error is shown in the Errors panel, never closes the editor."""
        def call():
            try:
                fn()
            except Exception as e:  # the one catch-all: a bug in a panel must not close the window
                message = f"{where}: {type(e).__name__}: {e}" if not isinstance(e, RteditError) else str(e)
                if not self.session.errors or self.session.errors[-1] != message:
                    self.session.report(message)
        return call

    def shortcuts(self) -> None:
        from imgui_bundle import imgui
        io = imgui.get_io()
        if io.want_text_input:
            return
        s, ui = self.session, self.ui
        if imgui.is_key_pressed(imgui.Key.space, False):
            ui.playback.playing = not ui.playback.playing
        if imgui.is_key_pressed(imgui.Key.left_arrow):
            actions.step(s, ui, -1)
        if imgui.is_key_pressed(imgui.Key.right_arrow):
            actions.step(s, ui, 1)
        if imgui.is_key_pressed(imgui.Key.home, False):
            ui.playback.time = 0.0
        if imgui.is_key_pressed(imgui.Key.end, False):
            ui.playback.time = actions.duration(s)
        if io.key_ctrl and imgui.is_key_pressed(imgui.Key.z, False):
            s.redo() if io.key_shift else s.undo()
        if io.key_ctrl and imgui.is_key_pressed(imgui.Key.o, False):
            actions.open_dialog(s, ui)
        if io.key_ctrl and imgui.is_key_pressed(imgui.Key.s, False):
            actions.save(s, ui)

    def windows(self) -> list:
        from imgui_bundle import hello_imgui
        return list(hello_imgui.get_runner_params().docking_params.dockable_windows)

    def menus(self) -> None:
        chrome.menus(self.session, self.ui, self.windows())

    def gui(self) -> None:
        _clear_in_window_colour()
        windows = self.windows()
        chrome.badge(self.session, self.ui, windows)
        chrome.notices(self.session, self.ui, windows)
        chrome.questions(self.session, self.ui)
        self.shortcuts()


def _docked_without_background(name: str, fn):
    """``fn`` for a dockable window that has no background of its own while docked.

    Docked windows tile the screen without overlapping, so the window clear (in
    the theme's window colour, see :func:`_clear_in_window_colour`) is their
    background: on a software rasteriser the backgrounds cost a third of a frame.
    Floating windows keep theirs. Every panel scrolls both ways rather than cut a control off.
    """
    def call():
        from imgui_bundle import hello_imgui, imgui
        fn()
        flags = imgui.WindowFlags_.horizontal_scrollbar.value
        if imgui.is_window_docked():
            flags |= imgui.WindowFlags_.no_background.value
        # The runner keeps its own copies of the windows: set the flags on the live one.
        for w in hello_imgui.get_runner_params().docking_params.dockable_windows:
            if chrome.panel_name(w.label) == name:
                w.imgui_window_flags = flags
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
    params.imgui_window_params.show_menu_bar = True
    params.imgui_window_params.show_menu_app = False
    params.imgui_window_params.show_menu_view = False
    params.callbacks.show_menus = app.menus
    params.callbacks.post_init = app.post_init
    params.callbacks.pre_new_frame = app.guarded("frame", app.pre_new_frame)
    params.callbacks.show_gui = app.gui
    params.callbacks.before_exit = app.close
    params.docking_params.docking_splits = [
        hello_imgui.DockingSplit("MainDockSpace", "BottomSpace", imgui.Dir.down, 0.30),
        hello_imgui.DockingSplit("MainDockSpace", "RightSpace", imgui.Dir.right, 0.34),
        hello_imgui.DockingSplit("RightSpace", "RightBottom", imgui.Dir.down, 0.50),
        hello_imgui.DockingSplit("MainDockSpace", "GridSpace", imgui.Dir.right, 0.45),
        hello_imgui.DockingSplit("GridSpace", "AnalysisSpace", imgui.Dir.down, 0.32),
    ]

    def window(label, space, panel):
        name = chrome.panel_name(label)
        draw = app.guarded(name, lambda: panel(app.session, app.ui))
        return hello_imgui.DockableWindow(label, space, _docked_without_background(name, draw))

    params.docking_params.dockable_windows = [window(*p) for p in PANELS]
    return params


def run(session: Session, *, test=None, size=(1600, 960)) -> EditorApp:
    """Open the editor window on ``session`` (blocks until it closes).

    Parameters
    ----------
    test : callable(test_context, app), optional
        An ImGui Test Engine test, queued once the window is up; it runs off
        the GL thread and reads what the GUI thread left in ``app.probe``.
    """
    import signal

    from imgui_bundle import hello_imgui, imgui, immapp
    app = EditorApp(session)
    params = runner_params(app, size=size)
    # SIGTERM is a request to quit, not a crash: close as the window's close button does.
    signal.signal(signal.SIGTERM, lambda *_: setattr(hello_imgui.get_runner_params(), "app_shall_exit", True))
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
                w, h = app.views.ctx.screen.size
                data = np.frombuffer(app.views.ctx.screen.read(components=3, alignment=1), np.uint8)
                app.probe["screen"] = data.reshape(h, w, 3)[::-1].copy()

        params.callbacks.register_tests = register
        params.callbacks.pre_new_frame = pre
        params.callbacks.before_swap = read_screen
    addons = immapp.AddOnsParams()
    addons.with_implot = True
    immapp.run(params, addons)
    return app
