"""rtedit batch transfer on a real local Dask cluster: equal to the single-clip command clip by clip, resumable,
safe when a worker is killed or the user presses Ctrl+C, roles across skeletons."""

from __future__ import annotations

import csv
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from batch_runs import BLAS_ENV, difference_in_heights, manifest_entries, rtedit, single_runs
from conftest import clip_path
from test_roles import SNAKE  # a skeleton without legs: no roles to match

TOLERANCE = 1e-9  # of body height
SETTINGS = ("-k", "5", "--amount", "0.8")
BATCH_SEED = 7


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    """20 synthetic clips and a style clip (the built-in sneak)."""
    from rtedit.io.bvh_writer import write_bvh
    from rtedit.synth import generate
    from rtedit.synth.library import write_library
    root = tmp_path_factory.mktemp("batch_transfer")
    write_library(root / "lib", 20, seed=3, cycles=2)
    write_bvh(generate("sneak", cycles=2, seed=1), root / "sneak.bvh")
    return root


def _clips(lib: Path) -> list:
    return sorted(p.relative_to(lib).as_posix() for p in lib.rglob("*.bvh"))


@pytest.fixture(scope="module")
def first_run(library):
    """The batch over the 20 clips with 2 local worker processes, and the single-clip command's results."""
    lib, out, ref = library / "lib", library / "out", library / "ref"
    proc = rtedit("batch", "transfer", lib, "--style", library / "sneak.bvh", *SETTINGS, "--seed", BATCH_SEED,
                  "-o", out, "--workers", "2")
    from rtedit.batch.clips import clip_seed
    argvs = []
    for rel in _clips(lib):
        (ref / rel).parent.mkdir(parents=True, exist_ok=True)
        argvs.append(["transfer", lib / rel, library / "sneak.bvh", *SETTINGS,
                      "--seed", clip_seed(BATCH_SEED, rel), "-o", ref / rel])
    single_runs(argvs, library)
    return proc, out, ref


def test_batch_equals_the_single_clip_command_clip_by_clip(library, first_run):
    proc, out, ref = first_run
    assert "20 clips: 20 given the style, 0 failed, 0 unchanged" in proc.stdout
    entries = manifest_entries(out)
    assert sorted(entries) == _clips(library / "lib")
    assert len({e["seed"] for e in entries.values()}) == 20  # each clip its own seed
    worst = max(difference_in_heights(ref / rel, out / rel) for rel in entries)
    assert worst < TOLERANCE, f"batch and single-clip results differ by {worst:.3g} body heights"
    summary = (out / "summary.csv").read_text().splitlines()
    assert summary[0].startswith("clip,seed,components,trunk_lean_before,trunk_lean_after")
    assert len(summary) == 21 and all(line.endswith(",") for line in summary[1:])  # no error column filled


def test_rerun_does_nothing_and_a_changed_input_is_redone(library, first_run):
    _, out, ref = first_run
    lib = library / "lib"
    before = {p: p.stat().st_mtime_ns for p in out.rglob("*.bvh")}
    manifest = (out / "manifest.jsonl").read_bytes()
    proc = rtedit("batch", "transfer", lib, "--style", library / "sneak.bvh", *SETTINGS, "--seed", BATCH_SEED,
                  "-o", out, "--workers", "1")
    assert "0 given the style, 0 failed, 20 unchanged" in proc.stdout
    assert {p: p.stat().st_mtime_ns for p in out.rglob("*.bvh")} == before
    assert (out / "manifest.jsonl").read_bytes() == manifest

    changed = _clips(lib)[4]
    from rtedit.io.bvh_writer import write_bvh
    from rtedit.synth.library import library_clip
    write_bvh(library_clip(99, seed=3).motion(2), lib / changed, force=True)
    proc = rtedit("batch", "transfer", lib, "--style", library / "sneak.bvh", *SETTINGS, "--seed", BATCH_SEED,
                  "-o", out, "--workers", "1")
    assert "1 given the style, 0 failed, 19 unchanged" in proc.stdout
    redone = {p for p, t in before.items() if p.stat().st_mtime_ns != t}
    assert redone == {out / changed}
    from rtedit.batch.clips import clip_seed
    single_runs([["transfer", lib / changed, library / "sneak.bvh", *SETTINGS, "--seed",
                  clip_seed(BATCH_SEED, changed), "-o", ref / changed, "--force"]], library)
    assert difference_in_heights(ref / changed, out / changed) < TOLERANCE


@pytest.fixture()
def client():
    """A local Dask cluster of 2 worker processes owned by the test (made as the batch makes its own), and a
    client on it."""
    from rtedit.batch.engine import dask_client
    with dask_client(2) as client:
        yield client


def _start_batch(library, out, cluster: tuple) -> subprocess.Popen:
    """The batch as a command in a session of its own (its process group is a terminal's foreground)."""
    return subprocess.Popen([sys.executable, "-m", "rtedit", "batch", "transfer", str(library / "lib"), "--style",
                             str(library / "sneak.bvh"), *SETTINGS, "--seed", str(BATCH_SEED), "-o", str(out),
                             *cluster], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True,
                            env=os.environ | BLAS_ENV)


def _wait_for_entries(out: Path, n: int, proc, timeout: float = 30) -> int:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        if (out / "manifest.jsonl").is_file():
            done = len(manifest_entries(out))
            if done >= n:
                return done
        time.sleep(0.02)
    raise AssertionError(f"the batch did not record {n} clips in time (exit {proc.poll()})")


def _run_and_act(library, out, cluster: tuple, after: int, act) -> tuple:
    """Start the batch (``cluster``: its cluster options), ``act(proc)`` once ``after`` clips are recorded,
    and wait for it: (exit status, stdout, stderr, clips recorded when the test acted)."""
    proc = _start_batch(library, out, cluster)
    try:
        recorded = _wait_for_entries(out, after, proc)
        act(proc)
        stdout, stderr = proc.communicate(timeout=50)
    finally:
        proc.kill()
    return proc.returncode, stdout, stderr, recorded


def test_a_worker_killed_mid_run_still_ends_with_every_output_complete(library, first_run, client):
    _, _, ref = first_run
    out = library / "out_killed"

    def kill_a_busy_worker(_):
        busy = [w for w, tasks in client.processing().items() if tasks]
        assert busy, "no worker was running a task when the test meant to kill one"
        pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
        os.kill(pid, signal.SIGKILL)

    status, stdout, stderr, recorded = _run_and_act(library, out, ("--scheduler", client.scheduler.address), 2,
                                                    kill_a_busy_worker)
    assert recorded < 20, "the batch was over before the kill"
    assert status == 0, stderr
    assert "20 given the style, 0 failed" in stdout
    entries = manifest_entries(out)
    assert all(e["status"] == "done" for e in entries.values()) and len(entries) == 20
    assert not [p for p in out.rglob(".*") if p.is_file()], "a temporary file was left"
    worst = max(difference_in_heights(ref / rel, out / rel) for rel in entries)
    assert worst < TOLERANCE


def test_ctrl_c_stops_cleanly_and_the_next_run_resumes(library, first_run):
    _, _, ref = first_run
    out = library / "out_interrupted"

    def ctrl_c(proc):  # as a terminal sends it: to every process of the command, its local workers too
        os.killpg(proc.pid, signal.SIGINT)

    status, _, stderr, _ = _run_and_act(library, out, ("--workers", "2"), 3, ctrl_c)
    assert status == 1
    assert stderr.startswith("rtedit: error: interrupted: ") and stderr.count("\n") == 1, stderr
    assert "run the same command again to resume" in stderr
    recorded = len(manifest_entries(out))
    assert 3 <= recorded < 20
    proc = rtedit("batch", "transfer", library / "lib", "--style", library / "sneak.bvh", *SETTINGS, "--seed",
                  BATCH_SEED, "-o", out, "--workers", "2")
    assert f"{recorded} unchanged" in proc.stdout and "0 failed" in proc.stdout
    assert len(manifest_entries(out)) == 20
    assert max(difference_in_heights(ref / rel, out / rel) for rel in _clips(library / "lib")) < TOLERANCE


def test_include_exclude_choose_clips_by_name(library, tmp_path):
    out = tmp_path / "walks"
    rtedit("batch", "transfer", library / "lib", "--style", library / "sneak.bvh", "-k", "3", "--include", "*walk*",
           "--exclude", "walk_0002.bvh", "-o", out, "--workers", "1")
    walks = [rel for rel in _clips(library / "lib") if "walk" in rel and not rel.endswith("walk_0002.bvh")]
    assert walks and sorted(manifest_entries(out)) == walks


def test_outputs_that_collide_or_replace_inputs_are_refused_before_any_work(library, tmp_path):
    lib = tmp_path / "cased"
    lib.mkdir()
    shutil.copy(library / "sneak.bvh", lib / "Walk.bvh")
    shutil.copy(library / "sneak.bvh", lib / "walk.bvh")
    proc = rtedit("batch", "transfer", lib, "--style", library / "sneak.bvh", "-o", tmp_path / "o", check=False)
    assert proc.returncode == 1 and proc.stderr.count("\n") == 1 and "would both write" in proc.stderr
    assert not (tmp_path / "o").exists()
    proc = rtedit("batch", "transfer", library / "lib", "--style", library / "sneak.bvh", "-o", library / "lib",
                  check=False)
    assert proc.returncode == 1 and "the output folder is inside the input folder" in proc.stderr
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    proc = rtedit("batch", "transfer", library / "lib", "--style", tmp_path / "none.bvh", "-o", tmp_path / "o",
                  check=False)
    assert proc.returncode == 1 and proc.stderr.count("\n") == 1 and "none.bvh" in proc.stderr


def test_a_style_learned_on_one_skeleton_goes_to_clips_of_another_through_the_roles(mocap, tmp_path):
    neutral, style = clip_path(mocap, "xia/neutral_01_000.bvh"), clip_path(mocap, "xia/strutting_01_000.bvh")
    bandai = clip_path(mocap, "bandai/dataset-1_walk_normal_001.bvh")
    lib = tmp_path / "lib"
    lib.mkdir()
    shutil.copy(bandai, lib / bandai.name)
    (lib / "stick.bvh").write_text(SNAKE + "\n".join(f"{i} 0 0 0 0 0 0 0 0 0 0 0" for i in range(40)) + "\n")
    from rtedit.io import save
    from rtedit.synth.face import face_take
    save(face_take("neutral").markers, lib / "face.c3d")
    out = tmp_path / "out"
    proc = rtedit("batch", "transfer", lib, "--style", style, "--style-neutral", neutral, "-o", out, "--workers", "2",
                  check=False)
    assert proc.returncode == 1
    assert sorted(proc.stderr.splitlines()) == [
        f"rtedit: error: {lib / 'face.c3d'}: not a skeleton: batch transfer gives skeletal clips a style (rtedit "
        "transfer takes marker takes and particles one at a time)",
        f"rtedit: error: {lib / 'stick.bvh'}: cannot find the joint for role 'left_hip' (needed to measure facing): "
        "neither the joint names nor the skeleton's shape show it; name it in a joint map, --joint-map map.json "
        'with {"left_hip": "<joint name>"} (rtedit info --json lists the roles found)']
    entries = manifest_entries(out)
    for failed in ("stick.bvh", "face.c3d"):
        assert entries[failed]["status"] == "failed" and not (out / failed).exists()
    with open(out / "summary.csv", newline="") as f:
        outputs = {row["clip"]: row["output"] for row in csv.DictReader(f)}
    assert outputs == {"face.c3d": "", "stick.bvh": "", bandai.name: str(out / bandai.name)}
    single_runs([["transfer", lib / bandai.name, style, "--style-neutral", neutral, "-o", tmp_path / "single.bvh"]],
                tmp_path)
    assert difference_in_heights(tmp_path / "single.bvh", out / bandai.name) < TOLERANCE

