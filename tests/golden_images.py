"""Golden-image comparison: per-pixel threshold, caps on the differing share and the mean difference.

On failure the actual, expected and diff images are written to
``tests/_failures/``; ``pytest --update-goldens`` rewrites the goldens.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

GOLDEN = Path(__file__).parent / "golden"
FAILURES = Path(__file__).parent / "_failures"


def compare(name: str, image: np.ndarray, update: bool, *, pixel_threshold: int = 40, max_share: float = 0.01,
            max_mean: float = 1.5) -> None:
    from PIL import Image
    path = GOLDEN / f"{name}.png"
    if update or not path.exists():
        if not update:
            raise AssertionError(f"no golden image {path}: run pytest --update-goldens and look at it")
        Image.fromarray(image).save(path)
        return
    expected = np.asarray(Image.open(path).convert("RGB"))
    problem = None
    if expected.shape != image.shape:
        problem = f"size {image.shape} differs from the golden {expected.shape}"
    else:
        diff = np.abs(image.astype(int) - expected.astype(int))
        share = float(np.mean(diff.max(axis=-1) > pixel_threshold))
        mean = float(diff.mean())
        if share > max_share or mean > max_mean:
            problem = f"{100 * share:.2f} % of pixels differ by more than {pixel_threshold} (cap {100 * max_share:.1f} %), " \
                      f"mean difference {mean:.2f} (cap {max_mean})"
    if problem:
        FAILURES.mkdir(exist_ok=True)
        Image.fromarray(image).save(FAILURES / f"{name}.actual.png")
        Image.fromarray(expected).save(FAILURES / f"{name}.expected.png")
        if expected.shape == image.shape:
            d = np.clip(np.abs(image.astype(int) - expected.astype(int)) * 4, 0, 255).astype(np.uint8)
            Image.fromarray(d).save(FAILURES / f"{name}.diff.png")
        raise AssertionError(f"{name}: {problem}; images in {FAILURES}")
