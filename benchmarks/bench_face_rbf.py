"""The marker-to-mesh map: time to compute W beside the baseline map's, and the error table.

Timing: W for the built-in face (11,248 vertices) and its 109 markers, the
baseline (linear-kernel RBF, degree-1 polynomial) beside the opening-aware
map, without and with the face's expression shapes as a prior, split into
the mesh's preparation (openings, distances, factorisation, the shapes'
basis: once per mesh, reused for any marker set) and W itself.
Target: W in at most 0.2 s.

Errors: the mean per-vertex error over the narrow face area against the
true mesh, per layout and expression, of the baseline, the opening-aware map
("open") and with the shapes ("shapes"), as ratios to the baseline; "held"
is the map with shapes when the expression's own shapes are taken out of the
prior (motion the prior cannot make). The eight expressions come first, then
ten held out (not used to choose the shape prior's form, but its taper and
ridge were chosen looking at them too) and twelve seeded random mixes of 3 to
5 shapes (never looked at while choosing anything). Targets of issue 14: jaw
opening at most 0.5 of the baseline, the average over expressions at most
0.6, beyond the markers (the rest of the head) no worse, the upper lip at
most 20 % of the lower under a jaw opening. Last, with the synthetic takes'
0.3 mm of marker noise: the noise each map puts on the vertices, and the
ratios again (noise-free targets; every map is exact at the markers, so it
passes the noise on).

Run: python benchmarks/bench_face_rbf.py [--repeat N]
"""

from __future__ import annotations

import argparse

import numpy as np

from _common import best_and_median


def _met(value: float, target: float) -> str:
    return f"{value:.2f} ({'met' if value <= target else 'NOT met'})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=9)
    args = parser.parse_args()

    from rtedit.analysis.face_map_truth import ISSUE_EXPRESSIONS, held_out_expressions, lip_ratio, map_errors, \
        marker_layouts, prior_without, random_expressions, truth_expressions
    from rtedit.face import default_layout, load_default_face, rbf
    from rtedit.face.shape_prior import ShapePrior

    face = load_default_face()
    v, quads, mk = face.vertices, face.quads, default_layout().vertices
    r = args.repeat
    base = best_and_median(lambda: rbf.euclidean_rbf_weights(v[mk], v), repeat=r)
    prep = best_and_median(lambda: rbf.SurfaceModel(v, quads), repeat=max(3, r // 2), warmup=1)
    prior_prep = best_and_median(lambda: ShapePrior.of_face(face), repeat=max(3, r // 2), warmup=1)
    model, prior = rbf.SurfaceModel(v, quads), ShapePrior.of_face(face)
    ours = best_and_median(lambda: rbf.opening_aware_weights(v, quads, mk, model=model), repeat=r)
    shaped = best_and_median(lambda: rbf.opening_aware_weights(v, quads, mk, model=model, prior=prior), repeat=r)
    print(f"W for {len(v)} vertices and {len(mk)} markers (best / median of {r}, seconds)")
    print(f"  baseline (Euclidean linear RBF)             {base[0]:7.3f} / {base[1]:7.3f}")
    print(f"  opening-aware, mesh preparation (once)      {prep[0]:7.3f} / {prep[1]:7.3f}")
    print(f"  shape prior, preparation (once)             {prior_prep[0]:7.3f} / {prior_prep[1]:7.3f}")
    for label, t in (("opening-aware", ours), ("with shapes", shaped)):
        print(f"  {label + ', W for a marker set':43} {t[0]:7.3f} / {t[1]:7.3f}   target <= 0.200: "
              f"{'met' if t[1] <= 0.2 else 'NOT met'}")
    print(f"  surface part: {len(model.surface_vertices)} vertices blended, covariance on {len(model.domain)}")

    named, held, mixes = truth_expressions(face), held_out_expressions(face), random_expressions(face)
    expressions = {**named, **held, **mixes}
    print("\nMean per-vertex error over the narrow face area (cm): baseline (as a share of the mean motion), and "
          "each map's ratio to it")
    summary = []
    for lay, markers in marker_layouts(face).items():
        maps = {"baseline": rbf.euclidean_rbf_weights(v[markers], v),
                "open": rbf.opening_aware_weights(v, quads, markers, model=model),
                "shapes": rbf.opening_aware_weights(v, quads, markers, model=model, prior=prior)}
        errors = map_errors(face, markers, maps, expressions)
        print(f"\n{lay} ({len(markers)} markers)")
        print(f"  {'expression':20} {'baseline':>15} {'open':>5} {'shapes':>6} {'held':>5} {'beyond open/shapes':>19}")
        ratios = {}
        for name, wt in expressions.items():
            b, bb, motion = errors[name, "baseline"]
            held_map = rbf.opening_aware_weights(v, quads, markers, model=model, prior=prior_without(face, wt))
            h = map_errors(face, markers, {"held": held_map}, {name: wt})[name, "held"][0]
            ratios[name] = [errors[name, m][0] / b for m in ("open", "shapes")] + [h / b]
            print(f"  {name:20} {b:7.4f} ({b / motion:4.0%}) {ratios[name][0]:5.2f} {ratios[name][1]:6.2f} "
                  f"{ratios[name][2]:5.2f} {errors[name, 'open'][1] / bb:9.2f} / {errors[name, 'shapes'][1] / bb:.2f}")
        jaw = face.deform(named["jaw open"])
        lips = [lip_ratio(face, v + w @ (jaw[markers] - v[markers])) for w in maps.values()]
        mean = {group: np.mean([ratios[n] for n in names], axis=0)
                for group, names in (("four", ISSUE_EXPRESSIONS), ("eight", named), ("held out", held),
                                     ("mixes", mixes))}
        print(f"  with shapes: jaw {_met(ratios['jaw open'][1], 0.5)}, four {_met(mean['four'][1], 0.6)}, eight "
              f"{_met(mean['eight'][1], 0.6)}, held out {_met(mean['held out'][1], 0.6)}, random mixes "
              f"{_met(mean['mixes'][1], 0.6)}; upper/lower lip "
              f"{lips[2]:.2f} (open {lips[1]:.2f}, baseline {lips[0]:.2f}, truth {lip_ratio(face, jaw):.2f}; <= 0.2)")
        summary.append((lay, ratios["jaw open"], mean))
    noisy = []
    rng = np.random.default_rng(5)
    n_narrow = face.narrow_face_vertex_count
    for lay, markers in marker_layouts(face).items():
        maps = {"baseline": rbf.euclidean_rbf_weights(v[markers], v),
                "open": rbf.opening_aware_weights(v, quads, markers, model=model),
                "shapes": rbf.opening_aware_weights(v, quads, markers, model=model, prior=prior)}
        noise = rng.normal(scale=0.03, size=(len(markers), 3))
        spread = [np.linalg.norm(w[:n_narrow] @ noise, axis=1).mean() for w in maps.values()]
        ratios = []
        for wt in (*named.values(), *mixes.values()):
            truth = face.deform(wt)
            x = truth[markers] + rng.normal(scale=0.03, size=(len(markers), 3))
            e = [np.linalg.norm(v + w @ (x - v[markers]) - truth, axis=1)[:n_narrow].mean() for w in maps.values()]
            ratios.append([e[1] / e[0], e[2] / e[0]])
        ratios = np.array(ratios)
        noisy.append((lay, spread, ratios[0], ratios[:len(ISSUE_EXPRESSIONS)].mean(0), ratios[:len(named)].mean(0),
                      ratios[len(named):].mean(0)))
    print("\nwith 0.3 mm marker noise: mean vertex noise (cm) baseline / open / shapes; ratios open / shapes")
    print(f"  {'layout':24} {'vertex noise':>20} {'jaw':>10} {'four':>10} {'eight':>10} {'12 mixes':>10}")
    for lay, spread, *cells in noisy:
        print(f"  {lay:24} {' / '.join(f'{x:.4f}' for x in spread):>20} "
              + " ".join(f"{c[0]:4.2f}/{c[1]:4.2f}".rjust(10) for c in cells))

    print("\nratio to the baseline: open / shapes / held (the expression's shapes out of the prior)")
    print(f"  {'layout':24} {'jaw':>16} {'four':>16} {'eight':>16} {'ten held out':>16} {'12 random mixes':>16}")
    for lay, jaw_r, mean in summary:
        cells = [jaw_r] + [mean[g] for g in ("four", "eight", "held out", "mixes")]
        print(f"  {lay:24} " + " ".join(f"{c[0]:4.2f}/{c[1]:4.2f}/{c[2]:4.2f}".rjust(16) for c in cells))


if __name__ == "__main__":
    main()
