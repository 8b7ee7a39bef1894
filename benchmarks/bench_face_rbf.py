"""The marker-to-mesh map: time to compute W beside the baseline map's, and the error table.

Timing: W for the built-in face (11,248 vertices) and its 109 markers, the
baseline (linear-kernel RBF, degree-1 polynomial) beside the opening-aware
map, the latter split into the mesh's preparation (openings, distances,
factorisation: once per mesh, reused for any marker set) and W itself.
Target: W in at most 0.2 s.

Errors: the mean per-vertex error over the narrow face area against the
true mesh, per layout and expression, baseline and opening-aware, the ratio
of the two; targets of issue 14: jaw opening at most 0.5 of the baseline,
the average over expressions at most 0.6, beyond the markers (the rest of
the head) no worse, the upper lip at most 20 % of the lower under a jaw
opening.

Run: python benchmarks/bench_face_rbf.py [--repeat N]
"""

from __future__ import annotations

import argparse

import numpy as np

from _common import best_and_median


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=9)
    args = parser.parse_args()

    from rtedit.analysis.face_map_truth import ISSUE_EXPRESSIONS, lip_ratio, map_errors, marker_layouts, \
        truth_expressions
    from rtedit.face import default_layout, load_default_face, rbf

    face = load_default_face()
    v, quads, mk = face.vertices, face.quads, default_layout().vertices
    r = args.repeat
    base = best_and_median(lambda: rbf.euclidean_rbf_weights(v[mk], v), repeat=r)
    prep = best_and_median(lambda: rbf.SurfaceModel(v, quads), repeat=max(3, r // 2), warmup=1)
    model = rbf.SurfaceModel(v, quads)
    ours = best_and_median(lambda: rbf.opening_aware_weights(v, quads, mk, model=model), repeat=r)
    total = best_and_median(lambda: rbf.opening_aware_weights(v, quads, mk), repeat=max(3, r // 2), warmup=1)
    print(f"W for {len(v)} vertices and {len(mk)} markers (best / median of {r}, seconds)")
    print(f"  baseline (Euclidean linear RBF)             {base[0]:7.3f} / {base[1]:7.3f}")
    print(f"  opening-aware, mesh preparation (once)      {prep[0]:7.3f} / {prep[1]:7.3f}")
    print(f"  opening-aware, W for a marker set           {ours[0]:7.3f} / {ours[1]:7.3f}   target <= 0.200: "
          f"{'met' if ours[1] <= 0.2 else 'NOT met'}")
    print(f"  opening-aware, preparation and W together   {total[0]:7.3f} / {total[1]:7.3f}")
    print(f"  surface part: {len(model.surface_vertices)} vertices blended, covariance on {len(model.domain)}")

    expressions = truth_expressions(face)
    names = list(expressions)
    print("\nMean per-vertex error over the narrow face area (cm): baseline (and as a share of the mean motion),"
          " opening-aware, their ratio")
    summary = []
    for lay, markers in marker_layouts(face).items():
        maps = {"baseline": rbf.euclidean_rbf_weights(v[markers], v),
                "ours": rbf.opening_aware_weights(v, quads, markers, model=model)}
        errors = map_errors(face, markers, maps, expressions)
        print(f"\n{lay} ({len(markers)} markers)")
        print(f"  {'expression':18} {'baseline':>17} {'ours':>8} {'ratio':>6} {'beyond ratio':>13}")
        ratios = []
        for name in names:
            (b, bb, motion), (o, ob, _) = errors[name, "baseline"], errors[name, "ours"]
            ratios.append(o / b)
            print(f"  {name:18} {b:8.4f} ({b / motion:4.0%}) {o:8.4f} {o / b:6.2f} {ob / bb:13.2f}")
        jaw = face.deform(expressions["jaw open"])
        lips = [lip_ratio(face, v + w @ (jaw[markers] - v[markers])) for w in maps.values()]
        four = float(np.mean(ratios[:len(ISSUE_EXPRESSIONS)]))
        beyond = max(errors[n, "ours"][1] / errors[n, "baseline"][1] for n in names)
        print(f"  jaw {ratios[0]:.2f} (<= 0.5: {'met' if ratios[0] <= 0.5 else 'NOT met'}), mean of the issue's "
              f"four {four:.2f}, of all {np.mean(ratios):.2f} (<= 0.6: {'met' if np.mean(ratios) <= 0.6 else 'NOT met'})"
              f", beyond at worst {beyond:.2f} (<= 1), upper/lower lip {lips[1]:.2f} (baseline {lips[0]:.2f}, "
              f"truth {lip_ratio(face, jaw):.2f}; <= 0.2)")
        summary.append((lay, ratios[0], four, float(np.mean(ratios))))
    print("\nlayout                     jaw  four  all")
    for lay, jaw_r, four, every in summary:
        print(f"  {lay:24} {jaw_r:4.2f}  {four:4.2f}  {every:4.2f}")


if __name__ == "__main__":
    main()
