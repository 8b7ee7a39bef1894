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
class UiState:
    """The interface's own state, shared by the panels.

    Attributes
    ----------
    playback : Playback
    selected : int or None
        The selected shown component (a grid cell).
    range : (start, stop) or None
        Frames of the joined timeline that ranged edits act on.
    camera_delta : list of float
        Yaw and pitch (degrees) and zoom factor the user added to the main view's camera.
    slider_before : EditState or None
        The state when a slider drag began (one undo step on release).
    inputs_seen : int
        Identity of the session's inputs when selection and range were last valid.
    """

    playback: Playback = field(default_factory=Playback)
    selected: int | None = None
    range: tuple | None = None
    camera_delta: list = field(default_factory=lambda: [0.0, 0.0, 1.0])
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
    dropped: list = field(default_factory=list)  # paths dropped on the window, opened next frame
    dialog: object = None                  # an open system file dialog (portable_file_dialogs)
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

    def fps(self) -> float:
        t = self.fps_times
        return (len(t) - 1) / (t[-1] - t[0]) if len(t) > 2 and t[-1] > t[0] else 0.0
