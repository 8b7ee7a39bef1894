"""Particle motions (explosions) on the method's commands: what differs from skeletons and faces.

``decompose`` reports what each component does to the plume
(:func:`rtedit.analysis.plume.component_features`), ``edit`` what an edit did
to the plume's top and drift and to the ground, ``transfer A B`` gives
explosion A the differing component(s) of B (the same particles, another
simulation: :mod:`rtedit.edit.particles`), and ``--attributes`` decomposes
per-particle attributes with the positions.
"""

from __future__ import annotations

from pathlib import Path

from rtedit.cli import numbers
from rtedit.cli.output import output_shown, print_json
from rtedit.errors import RteditError


def add_attributes_option(p) -> None:
    p.add_argument("--attributes", type=attribute_names, default=(), metavar="NAME[,NAME...]",
                   help="particles: decompose these per-particle attributes (temperature) with the positions, each "
                        "scaled to the positions' variance, so that edits carry them with the motion")


def attribute_names(text: str) -> tuple:
    import argparse
    names = tuple(n.strip() for n in text.split(","))
    if not all(names) or len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(f"expected attribute names separated by ',' (each once), got {text!r}")
    return names


def particles(data) -> bool:
    """Every input is a particle motion."""
    from rtedit.decompose.particles import is_particles
    return bool(data) and all(is_particles(d) for d in data)


def summary(model) -> dict:
    """``component_features`` (and the attributes decomposed) for a model of particles; ``{}`` otherwise."""
    from rtedit.decompose.particles import ParticleData
    fd = model.data_
    if not isinstance(fd, ParticleData):
        return {}
    from rtedit.analysis.plume import component_features
    features = component_features(model)
    out = {"component_features": features["components"], "best_components": features["best"],
           "feature_signals": features["signals"], "particles": fd.n_particles,
           "independence": model.independence}
    if fd.attribute_names:
        out["attributes"] = [{"name": n, "scale": s} for n, s in zip(fd.attribute_names, fd.attribute_scales)]
    return out


def print_features(s: dict) -> None:
    """The per-component correlations and the best component for each signal."""
    if "component_features" not in s:
        return
    best = s["best_components"]
    names = list(best)
    print(f"plume ({s['particles']} particles): r of each component's source with the plume's "
          + ", ".join(names))
    print(f"{'component':>9} " + " ".join(f"{n:>7}" for n in names))
    for row in s["component_features"]:
        print(f"{row['component']:9d} " + " ".join(f"{row[n]:+7.2f}" for n in names))
    print("  " + "; ".join(f"{name}: component {b['component']} (r = {b['r']:+.2f})" for name, b in best.items()))
    for a in s.get("attributes", ()):
        print(f"  {a['name']} decomposed with the positions (scaled by {a['scale']:.3g} to their variance)")


def edit_figures(model, outcome) -> dict:
    """For a particle edit: the plume's top and drift before and after, and what the ground rule moved."""
    from rtedit.decompose.particles import ParticleData
    fd = model.data_
    if not isinstance(fd, ParticleData):
        return {}
    from rtedit.analysis.plume import plume_signals
    from rtedit.edit.particles import above_ground, ground_of
    a, b = fd.frame_ranges[0]
    original = fd.motions[0]
    ground = ground_of(original)
    grounded = above_ground(fd.clip_motion(outcome.edited.x[a:b], 0), ground)
    before = plume_signals(original.positions, original.alive)
    after = plume_signals(outcome.result.positions, outcome.result.alive)
    return {"plume": {"top_first": [float(before.height[0]), float(after.height[0])],
                      "top_last": [float(before.height[-1]), float(after.height[-1])],
                      "rise": [before.rise(), after.rise()],
                      "drift": [before.horizontal_drift(), after.horizontal_drift()]},
            "ground": ground, **grounded.figures()}


def print_edit_figures(s: dict) -> None:
    if "plume" not in s:
        return
    p = s["plume"]
    print(f"  plume top {p['top_first'][0]:.2f} -> {p['top_last'][0]:.2f} before, {p['top_first'][1]:.2f} -> "
          f"{p['top_last'][1]:.2f} after (rise {p['rise'][0]:.2f} -> {p['rise'][1]:.2f}); horizontal drift "
          f"{p['drift'][0]:.2f} -> {p['drift'][1]:.2f}")
    if s["clamped"]:
        print(f"  ground rule: {s['clamped']} particle samples ({100 * s['clamped_share']:.1f} %) held at the ground "
              f"({s['ground']:.3g}), the deepest {s['deepest_below_ground']:.3g} below it")


def run_particle_transfer(args, data, inputs: tuple, spec) -> int:
    """``rtedit transfer A.npz B.npz``: explosion A with the component(s) in which B differs (the same particles)."""
    from rtedit import pipeline
    from rtedit.io import save
    for option, given in (("--style-neutral", args.style_neutral), ("--style-model", args.style_model),
                          ("--save-style", args.save_style), ("--translate", args.translate)):
        if given:
            raise RteditError(f"{option} is not for particles: explosions are joined and their differing "
                              "component(s) moved (rtedit transfer A B)")
    if args.timing != "base":
        raise RteditError("explosions keep A's timing (both start at their first frame): --timing style is for "
                          "skeletons and faces")
    if len(data) != 2:
        raise RteditError("a transfer between explosions takes two particle files, A and B")
    from rtedit.cli.method_commands import settings_from_args
    settings = settings_from_args(args, ranges=(None, args.style_range), transfer=spec)
    names = tuple(Path(p).name for p in inputs)
    model = numbers.fit_for_transfer(data, settings, names, args.component).model
    outcome = pipeline.produce(model, (), settings, data)
    save(outcome.result, args.output, force=args.force, inputs=inputs)
    if args.project:
        from rtedit.edit.project import Project, save_project
        save_project(Project(list(inputs), settings), args.project, force=args.force)
    s = {**outcome.transfer.summary(), **summary(model), "output": args.output}
    if args.json:
        print_json(s)
        return 0
    shares = ", ".join(f"{100 * v:.0f} %" for v in s["difference_shares"])
    print(f"component(s) {', '.join(map(str, s['components']))} of {model.n_components_} differ between {names[0]} "
          f"and {names[1]} (shares of the difference {shares}); {names[0]} takes {names[1]}'s at lambda "
          f"{s['amount']:g}")
    units = s["units"] if s["units"] != "unknown" else "units"
    for label, key in (("top at the last frame", "top_last"), ("rise of the top", "rise"),
                       ("horizontal drift", "drift")):
        print(f"  {label:22} A {s['base'][key]:7.2f}  B {s['style'][key]:7.2f}  result {s['result'][key]:7.2f} {units}")
    if s["moved_share"] is not None:
        print(f"  the top went {100 * s['moved_share']:.0f} % of the way from A's to B's")
    if s["clamped"]:
        print(f"  ground rule: {s['clamped']} particle samples ({100 * s['clamped_share']:.1f} %) held at the ground "
              f"({s['ground']:.3g}), the deepest {s['deepest_below_ground']:.3g} below it")
    print(f"written to {output_shown(args.output, outcome.result.n_frames)}")
    return 0
