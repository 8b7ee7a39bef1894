"""``--components``: the component motions beside the result on one USD stage
(written by :mod:`rtedit.render.usd_export`)."""

from __future__ import annotations

from pathlib import Path

from rtedit.errors import RteditError
from rtedit.io import USD


def add_components_option(p) -> None:
    p.add_argument("--components", action="store_true",
                   help="with a .usd/.usda/.usdc output: each component motion as its own prim beside the result")


def check_components_output(args) -> None:
    """Before any work: ``--components`` needs a USD output."""
    if getattr(args, "components", False) and Path(args.output).suffix.lower() not in USD:
        raise RteditError(f"{args.output}: --components writes the component motions beside the result on one "
                          "USD stage: give a .usd, .usda or .usdc output")
