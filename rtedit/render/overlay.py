"""The frame overlay: frame number and time in a corner of a rendered image.

Drawn with a built-in 5x7 bitmap font (no font files, the same pixels on
every machine), scaled by whole pixels with the image height, on a dark box
in the bottom-left corner. The same pixels go into ``rtedit render``'s
images (:meth:`FrameRenderer.image`) and into the editor's main view
(:meth:`FrameRenderer.draw_overlay`, written into the displayed texture).
"""

from __future__ import annotations

import numpy as np

GLYPHS = {  # 7 rows of 5 columns; '#' is ink
    "0": (".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###."),
    "1": ("..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###."),
    "2": (".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####"),
    "3": ("#####", "...#.", "..#..", "...#.", "....#", "#...#", ".###."),
    "4": ("...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#."),
    "5": ("#####", "#....", "####.", "....#", "....#", "#...#", ".###."),
    "6": ("..##.", ".#...", "#....", "####.", "#...#", "#...#", ".###."),
    "7": ("#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#..."),
    "8": (".###.", "#...#", "#...#", ".###.", "#...#", "#...#", ".###."),
    "9": (".###.", "#...#", "#...#", ".####", "....#", "...#.", ".##.."),
    "f": ("..##.", ".#..#", ".#...", "###..", ".#...", ".#...", ".#..."),
    "r": (".....", ".....", "#.##.", "##..#", "#....", "#....", "#...."),
    "a": (".....", ".....", ".###.", "....#", ".####", "#...#", ".####"),
    "m": (".....", ".....", "##.#.", "#.#.#", "#.#.#", "#...#", "#...#"),
    "e": (".....", ".....", ".###.", "#...#", "#####", "#....", ".###."),
    "s": (".....", ".....", ".####", "#....", ".###.", "....#", "####."),
    ".": (".....", ".....", ".....", ".....", ".....", ".##..", ".##.."),
    ":": (".....", ".##..", ".##..", ".....", ".##..", ".##..", "....."),
    "/": (".....", "....#", "...#.", "..#..", ".#...", "#....", "....."),
    "-": (".....", ".....", ".....", "#####", ".....", ".....", "....."),
    " ": (".....",) * 7,
}
INK = np.array([235, 238, 242], dtype=np.uint8)
BOX = np.array([18, 19, 22], dtype=np.uint8)
_MASKS = {c: np.array([[ch == "#" for ch in row] for row in rows]) for c, rows in GLYPHS.items()}


def frame_caption(frame: int, fps: float) -> str:
    """``frame 120  1.00 s``: the clip's frame and its time."""
    return f"frame {int(frame)}  {frame / fps:.2f} s"


def caption_image(text: str, scale: int = 2) -> np.ndarray:
    """RGB image (height, width, 3) of ``text`` on the overlay's box, ``scale`` pixels a font pixel.

    Characters without a glyph are left blank.
    """
    pad, gap = 2, 1
    mask = np.zeros((7 + 2 * pad, pad * 2 + len(text) * (5 + gap) - gap), dtype=bool)
    for i, ch in enumerate(text):
        glyph = _MASKS.get(ch)
        if glyph is not None:
            x = pad + i * (5 + gap)
            mask[pad:pad + 7, x:x + 5] = glyph
    mask = np.kron(mask, np.ones((scale, scale), dtype=bool))
    return np.where(mask[..., None], INK, BOX)


def overlay_scale(height: int) -> int:
    """Image pixels a font pixel for an image ``height`` pixels high (text about 3 % of it): 2 at 360, 3 at 720."""
    return max(1, round(int(height) / 230))


def corner(image_size: tuple[int, int], caption_size: tuple[int, int], margin: int = 6) -> tuple[int, int]:
    """(x, y) from the top left of the caption in the bottom-left corner of an image (width, height)."""
    return margin, max(0, image_size[1] - caption_size[1] - margin)


def draw_caption(img: np.ndarray, text: str) -> np.ndarray:
    """A copy of the RGB image with ``text`` in its bottom-left corner (clipped to the image)."""
    out = np.array(img, copy=True)
    cap = caption_image(text, overlay_scale(out.shape[0]))
    x, y = corner((out.shape[1], out.shape[0]), (cap.shape[1], cap.shape[0]))
    h, w = min(cap.shape[0], out.shape[0] - y), min(cap.shape[1], out.shape[1] - x)
    out[y:y + h, x:x + w] = cap[:h, :w]
    return out
