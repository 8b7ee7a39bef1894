"""Views of tracks: characters in lanes side by side, the component grid
(the paper's Fig. 4 layout), camera framing, labels, and the frame loop.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rtedit.motion.capsule_mesh import HEAD_RADIUS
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
        Move the camera target with the tracks' mean root position: by as
        much as it moved since the first frame, so a camera framed (or
        panned) off the characters' centre stays off it by as much.
    floor, body_size : float
        The ground height and the first track's body height, measured on the
        first draw.
    start : ndarray of shape (3,)
        The tracks' mean root position on the first frame, measured on the first draw.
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
    start: np.ndarray | None = None
    camera_now: Camera | None = None

    def camera_at(self, time_s: float) -> Camera:
        """The camera at ``time_s`` seconds: :attr:`camera`, moved with the tracks when following."""
        if not self.follow or not self.tracks:
            return self.camera
        if self.start is None:
            self.start = _center(self.tracks, 0.0)
        moved = _center(self.tracks, time_s * self.tracks[0].fps) - self.start
        t = self.camera.target
        return replace(self.camera, target=(t[0] + float(moved[0]), t[1], t[2] + float(moved[2])))


LANE_GAP = 0.25  # body heights between two lanes


def lane_axes(yaw: float) -> tuple[np.ndarray, np.ndarray]:
    """The horizontal directions a camera at ``yaw`` (degrees) sees as right and as away from it."""
    y = np.radians(yaw)
    return np.array([np.cos(y), 0.0, -np.sin(y)]), np.array([-np.sin(y), 0.0, -np.cos(y)])


@dataclass(frozen=True, eq=False)
class Footprint:
    """Where a track goes over its whole clip, unplaced, along the axes of a camera's view.

    Attributes
    ----------
    path : (low, high)
        The extent of its root path (the centroid of its points) along the
        sideways axis.
    body : (low, high)
        How far its points reach either side of that root, over the clip.
    ahead : ndarray of shape (n_frames,)
        Its root, frame by frame, along the axis away from the camera.
    fps : float
    height : float
        Its body height.
    """

    path: tuple
    body: tuple
    ahead: np.ndarray
    fps: float
    height: float

    @property
    def width(self) -> float:
        return (self.path[1] - self.path[0]) + (self.body[1] - self.body[0])

    def ahead_at(self, times: np.ndarray) -> np.ndarray:
        """The root along the away axis at ``times`` seconds (held at the last frame)."""
        return np.interp(np.asarray(times) * self.fps, np.arange(self.ahead.size), self.ahead)


def footprint(track, yaw: float) -> Footprint:
    """The :class:`Footprint` of ``track`` for a camera at ``yaw``, measured on every frame."""
    side, ahead = lane_axes(yaw)
    frames = np.arange(track.n_frames, dtype=np.float64)
    points = np.stack([track.positions_at(f) for f in frames]) - track.offset
    roots = np.stack([track.center_at(f) for f in frames]) - track.offset
    s, root_s = points @ side, roots @ side
    reach = s - root_s[:, None]
    return Footprint((float(root_s.min()), float(root_s.max())), (float(reach.min()), float(reach.max())),
                     roots @ ahead, float(track.fps), float(max(np.ptp(points[..., 1]), 1e-9)))


def lane_offsets(footprints: list, yaw: float = PRESETS["three-quarter"][0], gap: float = LANE_GAP) -> list:
    """World offsets that stand each footprint in a lane of its own, left to right as a camera at ``yaw`` sees them.

    A lane is as wide as its character's root path reaches sideways over
    the whole clip plus the body's reach either side of it; lanes are
    ``gap`` body heights apart and centred on the origin, so characters in
    their lanes never overlap on any frame, whatever their paths. Along the
    view the first starts on the line through the origin, and each other is
    set so that it is never further ahead of or behind the first than it
    must be (the middle of their difference over the clip): the nearer of
    two characters looks larger, and lanes must not cross in perspective.
    The same footprint given twice (a result that follows the base's path)
    gets the same lane width and the same place along the view.
    """
    side, ahead = lane_axes(yaw)
    space = gap * max(f.height for f in footprints)
    total = sum(f.width for f in footprints) + space * (len(footprints) - 1)
    times = np.linspace(0.0, max((f.ahead.size - 1) / f.fps for f in footprints), 200)
    first = footprints[0].ahead_at(times)
    left = -total / 2
    out = []
    for f in footprints:
        diff = f.ahead_at(times) - first
        along = -first[0] - (diff.max() + diff.min()) / 2
        out.append((left - (f.path[0] + f.body[0])) * side + along * ahead)
        left += f.width + space
    return out


def arrange_in_lanes(tracks: list, yaw: float = PRESETS["three-quarter"][0], gap: float = LANE_GAP) -> list:
    """Place each track in its own lane (:func:`lane_offsets`); one track stays where it is."""
    if len(tracks) < 2:
        return [tr.offset for tr in tracks]
    offsets = lane_offsets([footprint(tr, yaw) for tr in tracks], yaw, gap)
    for tr, off in zip(tracks, offsets):
        tr.place(off)
    return offsets


def _body_size(track) -> float:
    p = track.sample_positions(8)
    return float(max(np.ptp(p[..., 1]), 1e-9))


def camera_angles(preset: str = "three-quarter", yaw: float | None = None,
                  pitch: float | None = None) -> tuple[float, float]:
    """Yaw and pitch (degrees) of a preset, either replaced where given."""
    base_yaw, base_pitch = PRESETS.get(preset, PRESETS["three-quarter"])
    return (base_yaw if yaw is None else float(yaw)), (base_pitch if pitch is None else float(pitch))


def frame_view(tracks: list, size: tuple[int, int], *, preset: str = "three-quarter", yaw: float | None = None,
               pitch: float | None = None, zoom: float = 1.0, fill: float = 0.65, follow: bool = True) -> Camera:
    """A camera that shows every track on every frame (sampled over the clip).

    Following (the default) the characters are framed around their mean
    root position, frame by frame, as :meth:`View.camera_at` moves: the view
    is sized on how far they reach from it (bodies and lanes, not the path
    they walk together), so the camera keeps them large. Fixed, it frames
    everything they cover over the clip. Units and up axis do not matter.
    """
    yaw, pitch = camera_angles(preset, yaw, pitch)
    flat = np.array([1.0, 0.0, 1.0])
    duration = max((tr.n_frames - 1) / tr.fps for tr in tracks)
    count = 16 if follow else 32
    start = _center(tracks, 0.0) * flat
    samples = []
    for time_s in np.linspace(0.0, duration, count):
        moved = (_center(tracks, time_s * tracks[0].fps) * flat - start) if follow else 0.0
        samples += [tr.positions_at(min(time_s * tr.fps, tr.n_frames - 1)) - moved for tr in tracks]
    cam = fit(np.concatenate(samples), yaw=yaw, pitch=pitch, aspect=size[0] / size[1], fill=fill)
    return cam.zoom(1.0 / zoom)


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
            cam = view.camera_at(time_s)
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

    def image(self, views: list[View], time_s: float, labels: bool = True, frame_overlay: bool = False) -> np.ndarray:
        """RGB image (height, width, 3) of the views at ``time_s``, with the frame and time if ``frame_overlay``."""
        self.draw(views, time_s)
        img = self.target.read()
        if labels:
            img = draw_labels(img, views)
        if frame_overlay:
            from rtedit.render.overlay import draw_caption
            img = draw_caption(img, caption_at(views))
        return img

    def draw_overlay(self, text: str) -> None:
        """Write the frame overlay's ``text`` into the resolved image (after :meth:`Target.resolve`)."""
        from rtedit.render.overlay import caption_image, corner, overlay_scale
        cap = caption_image(text, overlay_scale(self.size[1]))
        x, y = corner(self.size, (cap.shape[1], cap.shape[0]))
        h, w = min(cap.shape[0], self.size[1] - y), min(cap.shape[1], self.size[0] - x)
        rgba = np.concatenate([cap[:h, :w], np.full((h, w, 1), 255, np.uint8)], axis=-1)[::-1]
        self.target.texture.write(np.ascontiguousarray(rgba).tobytes(), viewport=(x, self.size[1] - y - h, w, h))

    def release(self) -> None:
        """Release the target, and the renderer with everything it made when it is this one's own."""
        self.renderer.idle()
        self.target.release()
        if self._own_renderer:
            self.renderer.release()


def caption_at(views: list[View]) -> str:
    """The frame overlay's text for the frame last drawn: the first character's frame and time."""
    from rtedit.render.overlay import frame_caption
    track = next(tr for v in views for tr in v.tracks)
    return frame_caption(int(round(track.current)), track.fps)


def _nice_step(x: float) -> float:
    exp = np.floor(np.log10(max(x, 1e-12)))
    for m in (1, 2, 5, 10):
        if m * 10 ** exp >= x:
            return float(m * 10 ** exp)
    return float(10 ** (exp + 1))


def label_font(height: int):
    """The labels' font for an image ``height`` pixels high and its line height (PIL)."""
    from PIL import ImageFont
    font_size = max(11, int(height / 38))
    try:
        font = ImageFont.load_default(size=font_size)
    except TypeError:  # Pillow without FreeType
        font = ImageFont.load_default()
    return font, font_size * 1.2


def draw_labels(img: np.ndarray, views: list[View]) -> np.ndarray:
    """View titles and character labels over the image (PIL)."""
    from PIL import Image, ImageDraw
    pil = Image.fromarray(img)
    draw = ImageDraw.Draw(pil)
    font, line_height = label_font(img.shape[0])
    for view in views:
        x, y = view.viewport[:2]
        if view.title:
            draw.text((x + 8, y + 6), view.title, fill=(225, 228, 235), font=font)
        labelled = [tr for tr in view.tracks if tr.layer.label]
        places = label_places(view, labelled, [draw.textlength(tr.layer.label, font=font) for tr in labelled],
                              line_height)
        for tr, (lx, ly) in zip(labelled, places):
            draw.text((x + lx, y + ly), tr.layer.label, fill=(240, 240, 245), font=font)
    return np.asarray(pil)


def label_places(view: View, tracks: list, widths: list, line_height: float) -> list[tuple[float, float]]:
    """Top-left corners (viewport pixels) of labels centred above each track's highest point.

    A label that would overlap one placed before it, or another character
    of the view, moves up until it clears it, so that names stay readable
    and cover no one, however close the characters stand.
    """
    cam = view.camera_now or view.camera
    _, _, vw, vh = view.viewport
    bodies = [(tr, screen_box(tr, cam, vw, vh)) for tr in view.tracks]
    placed: list[tuple[float, float, float, float]] = []
    for tr, width in zip(tracks, widths):
        top = tr.positions_at(tr.current)
        anchor = top[np.argmax(top[:, 1])] + np.array([0.0, 0.08 * _body_size(tr), 0.0])
        px, py = cam.project(anchor[None], vw, vh)[0]
        left, top_y = px - width / 2, py - line_height
        others = placed + [box for other, box in bodies if other is not tr]
        while True:
            hit = [t for l, t, r, b in others if left < r and left + width > l and top_y < b and top_y + line_height > t]
            if not hit:
                break
            top_y = min(hit) - line_height
        placed.append((left, top_y, left + width, top_y + line_height))
    return [(left, top_y) for left, top_y, _, _ in placed]


def screen_box(track, camera: Camera, width: int, height: int) -> tuple[float, float, float, float]:
    """(left, top, right, bottom) pixels of what the track draws at its current frame.

    Its points projected, grown by the largest drawn radius (a skeleton's
    head, a cloud's point size) at their distance.
    """
    p = track.positions_at(track.current)
    px = camera.project(p, width, height)
    layer = track.layer
    radius = HEAD_RADIUS * layer.height if hasattr(layer, "height") else getattr(layer, "size", 0.0)
    forward = np.asarray(camera.target, dtype=np.float64) - camera.position
    depth = max(float(((p - camera.position) @ (forward / np.linalg.norm(forward))).min()), 1e-9)
    grow = radius * height / (2 * np.tan(np.radians(camera.fov) / 2) * depth)
    (l, t), (r, b) = px.min(axis=0), px.max(axis=0)
    return float(l - grow), float(t - grow), float(r + grow), float(b + grow)
