"""``--components`` on a USD output: the result and each component motion side by side on one stage.

A model's component motions are Eq. 3 / 8 (``E{x} + P A u`` masked to the
component, or to a merged group), from the sources after the edits; they are
written beside the result by :func:`rtedit.io.usd_files.save_usd_side_by_side`
as ``/Root/Result``, ``/Root/C1``, ``/Root/C2``... (a merged group
``/Root/C1_3``): the component grid as a scene another tool can open.
"""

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


def write_components(result, model, sources, groups, path, *, force: bool = False, inputs: tuple = ()) -> None:
    """The result and every component (group) motion of ``model`` at ``sources`` side by side.

    Parameters
    ----------
    sources : ndarray of shape (n_frames, k)
        The component values (after the edits).
    groups : list of list of int
        0-based components shown together (merges); one prim each.
    """
    from rtedit.io.usd_files import save_usd_side_by_side
    motions = [model.data_.decode(model.component_matrix(g, sources)) for g in groups]
    names = ["Result"] + ["C" + "_".join(str(i + 1) for i in g) for g in groups]
    save_usd_side_by_side([result, *motions], path, names=names, force=force, inputs=inputs)
