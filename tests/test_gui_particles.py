"""The explosion demo in the real editor under Xvfb (issue 17): ``rtedit demo explosion``'s session opens
decomposed with the plume's height component selected and scaled about the first frame, the original and the
edited plume side by side as sprites, and the height's slider changes the plume's pixels on the next frame.

Scenarios are in gui_scenarios_particles.py, each in its own editor process.
"""

from __future__ import annotations

from gui_runner import scenario


def test_the_explosion_demo_opens_and_the_height_slider_changes_the_plume_on_the_next_frame(display, workdir,
                                                                                            tmp_path):
    r = scenario("particles.height", display, workdir, tmp_path)
    # The original as recorded, and the processed result (what Export writes) while it matches the edits
    assert r["tracks"] == ["ParticlePointsTrack", "ParticlePointsTrack"] and r["labels"][1] == "result"
    assert r["preview_gpu"] and r["original_cpu"]
    assert r["selected"] == r["height"] and r["weights"][r["height"]] == 1.5
    assert r["records"] == [f"scale component {r['height'] + 1}: x1.5, about frame 0"]
    assert r["gpu_cpu_max"] < 1e-3  # the live GPU path draws the anchored scale where the CPU puts it
    assert r["weight_after"] == 0.5 and r["frames_after"] <= 1
    # The live GPU preview, or the processed result if it was already remade for the new weight
    assert r["tracks_after"][1] in ("ParticleModelTrack", "ParticlePointsTrack")
    assert r["right_changed_share"] > 0.005 and r["left_changed_share"] < 0.001
    assert r["gpu_cpu_max_after"] < 1e-3
    assert r["records_after"] == [f"scale component {r['height'] + 1}: x0.5, about frame 0"]
    assert r["trails_changed_share"] > 0.001
