"""What the interface itself remembers: playhead, selection, camera, text fields, open jobs.

None of it decides a result (that is the session's :class:`~rtedit.app.session.EditState`),
so none of it is undone, saved in a project or autosaved.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Playback:
    """The playhead.

    Attributes
    ----------
    time : float
        Seconds into the base clip.
    playing, loop : bool
    animate_amount : bool
        Sweep lambda while playing; only what is shown changes, never the edit.
    """

    time: float = 0.0
    playing: bool = True
    loop: bool = True
    animate_amount: bool = False


@dataclass
class ViewCamera:
    """How the main view looks at the characters: orbit, zoom, pan, following or fixed.

    Attributes
    ----------
    preset : str
        The last preset chosen (:data:`~rtedit.render.camera.PRESETS`); the
        lanes run across its view.
    yaw, pitch : float
        Degrees (pitch -89 to 89).
    zoom : float
        Factor on the framed distance (smaller is closer).
    pan : (x, y, z)
        World offset of the camera target from where the framing put it.
    follow : bool
        Move with the characters' root, or stay fixed.
    reframe : bool
        Frame all on the next draw (then zoom 1, no pan).
    """

    preset: str = "three-quarter"
    yaw: float = 35.0
    pitch: float = 12.0
    zoom: float = 1.0
    pan: tuple = (0.0, 0.0, 0.0)
    follow: bool = True
    reframe: bool = False

    def orbit(self, dx: float, dy: float) -> None:
        """Turn by a mouse move of (dx, dy) pixels."""
        self.yaw -= dx * 0.3
        self.pitch = min(max(self.pitch + dy * 0.3, -89.0), 89.0)

    def dolly(self, wheel: float) -> None:
        self.zoom = min(max(self.zoom * 0.9 ** wheel, 1e-3), 1e3)

    def pan_by(self, dx: float, dy: float, distance: float, fov: float, height: float) -> None:
        """Slide the target so the scene follows a mouse move of (dx, dy) pixels in a view ``height`` high."""
        import numpy as np
        per_pixel = 2 * distance * np.tan(np.radians(fov) / 2) / max(height, 1.0)
        y, p = np.radians(self.yaw), np.radians(self.pitch)
        right = np.array([np.cos(y), 0.0, -np.sin(y)])
        up = np.array([-np.sin(y) * np.sin(p), np.cos(p), -np.cos(y) * np.sin(p)])
        self.pan = tuple(float(v) for v in np.asarray(self.pan) + (-dx * right + dy * up) * per_pixel)

    def look(self, preset: str) -> None:
        """A preset's angles, framed anew."""
        from rtedit.render.camera import PRESETS
        self.preset = preset
        self.yaw, self.pitch = PRESETS[preset]
        self.reframe = True

    def reset(self) -> None:
        """The opening view: three-quarter, following, framed."""
        from dataclasses import fields
        opening = ViewCamera(reframe=True)
        for f in fields(self):
            setattr(self, f.name, getattr(opening, f.name))


@dataclass
class UiState:
    """The interface's own state, shared by the panels.

    Attributes
    ----------
    playback : Playback
    selected : int or None
        The selected shown component (a grid cell).
    range : (start, stop) or None
        Frames of the joined timeline that ranged edits act on.
    camera : ViewCamera
        The main view's camera controls.
    frame_overlay : bool
        Show the frame number and time in the main view.
    slider_before : EditState or None
        The state when a slider drag began (one undo step on release).
    inputs_seen : int
        Identity of the session's inputs when selection and range were last valid.
    """

    playback: Playback = field(default_factory=Playback)
    selected: int | None = None
    range: tuple | None = None
    camera: ViewCamera = field(default_factory=ViewCamera)
    frame_overlay: bool = False
    slider_before: object = None
    inputs_seen: int = 0
    open_path: str = ""
    save_path: str = ""
    export_path: str = ""
    project_path: str = ""
    copy_path: str = ""
    copy_component: int = 1
    copy_gain: float = 1.0
    merge_ticked: set = field(default_factory=set)
    merge_weights: str = ""
    pending_decomposition: object = None   # Decomposition edited before Re-decompose
    recovery_offered: bool = False
    pending_open: list = field(default_factory=list)  # paths waiting for "discard unsaved edits?"
    show_keys: bool = False
    errors_seen: int = 0                   # errors the user has seen in the Errors panel
    errors_noticed: int = 0                # errors already shown as a notice over the main view
    notice_until: float = 0.0              # time.monotonic() when the notice goes away
    dropped: list = field(default_factory=list)  # paths dropped on the window, opened next frame
    dialog: object = None                  # an open system file dialog (portable_file_dialogs)
    dialog_kind: str = "open"              # what its answer is for: open, project, export
    video: object = None                   # a running VideoExport
    frames: int = 0
    fps_times: list = field(default_factory=list)
    draw_views: bool = True                # off only to measure the interface's own cost
    probe: dict = field(default_factory=dict)  # GL-thread read-backs for GUI tests
    views: object = None                   # ViewTargets, once the GL context exists
    timeline_view: tuple | None = None     # frames (start, stop) the Timeline shows; None: the whole joined timeline
    timeline_drag: str = ""                # what the mouse drag on the Timeline does: scrub, pan or overview
    curves_scrub: bool = False             # a left drag in the Curves plot is moving the playhead
    curves_cache: object = None            # the Curves panel's edited sources and decimated lines
    face_heat: bool = True                 # the Face panel paints the selected component's influence
    face_markers: bool = False             # the Face panel shows the markers on the face
    face_grid: bool = False                # the Components panel draws a face model's components as faces

    def fps(self) -> float:
        t = self.fps_times
        return (len(t) - 1) / (t[-1] - t[0]) if len(t) > 2 and t[-1] > t[0] else 0.0
