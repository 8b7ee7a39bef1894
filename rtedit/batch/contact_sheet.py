"""The contact sheet of ``rtedit batch render``: ``index.html``, every preview with its figures."""

from __future__ import annotations

import html
import os
from pathlib import Path

from rtedit.io.safe_write import write_text

FIGURES = (("frames", "frames", "{:d}"), ("fps", "fps", "{:g}"), ("duration", "seconds", "{:.2f}"),
           ("joints", "joints", "{:d}"), ("height_m", "height m", "{:.2f}"), ("trunk_lean", "lean °", "{:.1f}"),
           ("knee_flexion", "knee °", "{:.1f}"), ("root_speed_m_s", "speed m/s", "{:.2f}"))

STYLE = """
body { font: 13px system-ui, sans-serif; margin: 16px; background: #f4f4f4; color: #222; }
h1 { font-size: 18px; margin: 0 0 12px; }
.sheet { display: grid; align-items: start; grid-template-columns: repeat(auto-fill, minmax(%(w)dpx, 1fr)); gap: 12px; }
figure { margin: 0; background: #fff; border: 1px solid #ddd; border-radius: 4px; padding: 6px; }
figure img, figure video { width: 100%%; height: auto; display: block; background: #ccc; }
figcaption { margin-top: 4px; }
figcaption .name { font-weight: 600; word-break: break-all; }
figcaption dl { display: grid; grid-template-columns: auto 1fr auto 1fr; gap: 0 6px; margin: 4px 0 0; }
figcaption dt { color: #777; } figcaption dd { margin: 0; }
.failed { border-color: #c33; } .failed .error { color: #c33; word-break: break-all; }
"""


def _figures(row: dict) -> str:
    cells = []
    for key, label, form in FIGURES:
        v = row.get(key)
        cells.append(f"<dt>{html.escape(label)}</dt><dd>{'-' if v is None else html.escape(form.format(v))}</dd>")
    return "<dl>" + "".join(cells) + "</dl>"


def _card(row: dict, folder: Path) -> str:
    name = html.escape(row["clip"])
    if row.get("error"):
        return (f'<figure class="failed"><figcaption><div class="name">{name}</div>'
                f'<div class="error">{html.escape(row["error"])}</div></figcaption></figure>')
    src = html.escape(Path(os.path.relpath(row["output"], folder)).as_posix(), quote=True)
    shown = (f'<video src="{src}" muted loop autoplay playsinline></video>' if src.lower().endswith(".mp4")
             else f'<img src="{src}" alt="{name}">')
    return (f'<figure><a href="{src}">{shown}</a>'
            f'<figcaption><div class="name">{name}</div>{_figures(row)}</figcaption></figure>')


def write_contact_sheet(path: Path, rows: list, width: int) -> Path:
    """``index.html`` at ``path`` with one card per row (``clip``, ``output``, the figures, or ``error``),
    previews linked relative to the page (MP4 as looping videos); replaces an earlier sheet."""
    path = Path(path)
    failed = sum(bool(r.get("error")) for r in rows)
    clips = f"{len(rows)} clip{'' if len(rows) == 1 else 's'}"
    cards = "\n".join(_card(r, path.parent) for r in rows)
    page = (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>rtedit previews ({clips})</title><style>{STYLE % {'w': max(240, min(width, 360))}}</style>"
            f"</head><body>\n<h1>{clips}, {failed} failed</h1>\n<div class=\"sheet\">\n{cards}\n</div>"
            f"\n</body></html>\n")
    return write_text(path, page, force=True)
