"""Views of tracks: several characters side by side, the component grid
(the paper's Fig. 4 layout), camera framing, labels, and the frame loop.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rtedit.render.camera import PRESETS, Camera, fit
from rtedit.render.renderer import Renderer, Scene
from rtedit.render.target import Target


@dataclass
class View:
    """Tracks drawn together in one viewport through one camera.

    Attributes
    ----------
    tracks : list of Track
    camera : Camera
    viewport : (x, y, width, height)
        In pixels, y from the top of the image.
    title : str
        Drawn at the top of the viewport.
    follow : bool
        Move the camera target with the tracks' mean root position.
    floor, body_size : float
        The ground height and the first track's body height, measured on the
        first draw.
    camera_now : Camera
        The camera of the last draw (following the tracks), for labels.
    """

    tracks: list
    camera: Camera
    viewport: tuple
    title: str = ""
    follow: bool = True
    ground: bool = True
    floor: float | None = None
    body_size: float | None = None
    camera_now: Camera | None = None


def arrange_side_by_side(tracks: list, spacing: float = 0.75) -> None:
    """Stand tracks in a row along X, ``spacing`` body heights apart, each starting at its slot."""
    if len(tracks) < 2:
        return
    size = _body_size(tracks[0])
    for i, tr in enumerate(tracks):
        tr.place((0.0, 0.0, 0.0))
        start = tr.center_at(0) * np.array([1.0, 0.0, 1.0])
        slot = np.array([(i - (len(tracks) - 1) / 2) * spacing * size, 0.0, 0.0])
        tr.place(slot - start)


def _body_size(track) -> float:
    p = track.sample_positions(8)
    return float(max(np.ptp(p[..., 1]), 1e-9))


def frame_view(tracks: list, size: tuple[int, int], *, preset: str = "three-quarter", yaw: float | None = None,
               pitch: float | None = None, zoom: float = 1.0, fill: float = 0.65) -> Camera:
    """A camera that frames the tracks: height from their whole clips, target on their centre.

    The view is sized on the characters' body extent (not their path), so a
    camera that follows the root keeps them large; units and up axis do not
    matter.
    """
    base_yaw, base_pitch = PRESETS.get(preset, PRESETS["three-quarter"])
    yaw = base_yaw if yaw is None else yaw
    pitch = base_pitch if pitch is None else pitch
    samples = np.concatenate([np.stack([_pose_relative(tr, t) for t in np.linspace(0, tr.n_frames - 1, min(16, tr.n_frames))])
                              .reshape(-1, 3) for tr in tracks])
    cam = fit(samples, yaw=yaw, pitch=pitch, aspect=size[0] / size[1], fill=fill)
    center = _center(tracks, 0)
    cam = replace(cam, target=(float(center[0]), cam.target[1], float(center[2])))
    return cam.zoom(1.0 / zoom)


def _pose_relative(track, t: float) -> np.ndarray:
    p = track.positions_at(t)
    c = p.mean(axis=0) * np.array([1.0, 0.0, 1.0])
    return p - c + track.offset * np.array([1.0, 0.0, 1.0])


def _center(tracks, t: float) -> np.ndarray:
    return np.mean([tr.center_at(min(t * tr.fps / tracks[0].fps, tr.n_frames - 1)) for tr in tracks], axis=0)


def grid_viewports(n: int, size: tuple[int, int]) -> list[tuple[int, int, int, int]]:
    """Cells for ``n`` views, row by row, as square as the image allows."""
    width, height = size
    cols = int(np.ceil(np.sqrt(n * width / height / (16 / 9)))) if n > 1 else 1
    cols = max(1, min(n, cols if cols * int(np.ceil(n / cols)) >= n else cols + 1))
    rows = int(np.ceil(n / cols))
    w, h = width // cols, height // rows
    return [((i % cols) * w, (i // cols) * h, w, h) for i in range(n)]


def ground_height(tracks) -> float:
    """The lowest point the tracks reach (their floor)."""
    return float(min(tr.sample_positions(24)[..., 1].min() for tr in tracks))


class FrameRenderer:
    """Renders views into one image per time step, headless or into a window's framebuffer.

    Parameters
    ----------
    ctx : moderngl.Context
    size : (width, height)
        In pixels.
    renderer : Renderer, optional
        Shared with other frame renderers (the editor's views); without one
        it makes its own, released with it.
    antialias : {"auto", "msaa", "fxaa", "none"}
        See :class:`~rtedit.render.target.Target`.
    """

    def __init__(self, ctx, size: tuple[int, int], renderer: Renderer | None = None, antialias: str = "auto"):
        self.ctx = ctx
        self.size = size
        self.renderer = renderer or Renderer(ctx)
        self._own_renderer = renderer is None
        self.target = Target(ctx, size, self.renderer.shaders, antialias)

    def draw(self, views: list[View], time_s: float) -> None:
        """Draw every view at ``time_s`` seconds into the target."""
        h = self.size[1]
        scenes = []
        for view in views:
            if not view.tracks:
                continue
            for tr in view.tracks:
                tr.current = min(time_s * tr.fps, tr.n_frames - 1)
                tr.set_frame(tr.current)
            first = view.tracks[0]
            cam = view.camera
            if view.follow:
                cam = cam.follow(_center(view.tracks, time_s * first.fps))
            if view.floor is None:
                view.floor = ground_height(view.tracks)
            if view.body_size is None:
                view.body_size = _body_size(first)
            x, y, vw, vh = view.viewport
            scene = Scene([tr.layer for tr in view.tracks], cam, ground=view.ground, ground_height=view.floor,
                          grid_step=_nice_step(view.body_size / 4), extent=view.body_size * 6)
            viewport = (x, h - y - vh, vw, vh)
            self.renderer.splat(scene, viewport)  # compute work first: llvmpipe waits for prior draws
            scenes.append((view, scene, viewport))
            view.camera_now = cam
        self.target.msaa.use()
        # One whole-target clear when the views share a background: on a software rasteriser
        # a clear limited to a viewport costs about a millisecond, the whole-target one nothing.
        backgrounds = {scene.background for _, scene, _ in scenes}
        shared = backgrounds.pop() if len(backgrounds) == 1 else None
        self.ctx.clear(*(shared or (0.07, 0.075, 0.085)), 1.0, depth=1.0)
        for view, scene, viewport in scenes:
            self.renderer.render(scene, self.target.msaa, viewport, clear=shared is None, prepared=True)

    def image(self, views: list[View], time_s: float, labels: bool = True) -> np.ndarray:
        """RGB image (height, width, 3) of the views at ``time_s``."""
        self.draw(views, time_s)
        img = self.target.read()
        if labels:
            img = draw_labels(img, views)
        return img

    def release(self) -> None:
        """Release the target, and the renderer with everything it made when it is this one's own."""
        self.renderer.idle()
        self.target.release()
        if self._own_renderer:
            self.renderer.release()


def _nice_step(x: float) -> float:
    exp = np.floor(np.log10(max(x, 1e-12)))
    for m in (1, 2, 5, 10):
        if m * 10 ** exp >= x:
            return float(m * 10 ** exp)
    return float(10 ** (exp + 1))


def draw_labels(img: np.ndarray, views: list[View]) -> np.ndarray:
    """View titles and character labels over the image (PIL)."""
    from PIL import Image, ImageDraw, ImageFont
    pil = Image.fromarray(img)
    draw = ImageDraw.Draw(pil)
    h = img.shape[0]
    font_size = max(11, int(h / 38))
    try:
        font = ImageFont.load_default(size=font_size)
    except TypeError:  # Pillow without FreeType
        font = ImageFont.load_default()
    for view in views:
        x, y = view.viewport[:2]
        if view.title:
            draw.text((x + 8, y + 6), view.title, fill=(225, 228, 235), font=font)
        labelled = [tr for tr in view.tracks if tr.layer.label]
        places = label_places(view, labelled, [draw.textlength(tr.layer.label, font=font) for tr in labelled],
                              font_size * 1.2)
        for tr, (lx, ly) in zip(labelled, places):
            draw.text((x + lx, y + ly), tr.layer.label, fill=(240, 240, 245), font=font)
    return np.asarray(pil)


def label_places(view: View, tracks: list, widths: list, line_height: float) -> list[tuple[float, float]]:
    """Top-left corners (viewport pixels) of labels centred above each track's highest point.

    A label that would overlap one placed before it moves up a line, so
    characters standing close together keep readable names.
    """
    cam = view.camera_now or view.camera
    _, _, vw, vh = view.viewport
    placed: list[tuple[float, float, float, float]] = []
    for tr, width in zip(tracks, widths):
        top = tr.positions_at(tr.current)
        anchor = top[np.argmax(top[:, 1])] + np.array([0.0, 0.08 * _body_size(tr), 0.0])
        px, py = cam.project(anchor[None], vw, vh)[0]
        left, top_y = px - width / 2, py - line_height
        while any(left < r and left + width > l and top_y < b and top_y + line_height > t for l, t, r, b in placed):
            top_y -= line_height
        placed.append((left, top_y, left + width, top_y + line_height))
    return [(left, top_y) for left, top_y, _, _ in placed]
