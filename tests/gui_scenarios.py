"""GUI scenarios run in a real editor window (under Xvfb) by the ImGui Test Engine.

Usage: python gui_scenarios.py SCENARIO WORKDIR  -> writes WORKDIR/SCENARIO.json

The test functions run off the GL thread: they drive widgets by label and
read what the GUI thread left in ``app.probe`` (pixels, captured positions).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np
from imgui_bundle import hello_imgui, imgui

from rtedit.app.runner import run
from rtedit.app.session import Session
from rtedit.cli.app_commands import demo_session
from rtedit.io.bvh_writer import write_bvh
from rtedit.motion.kinematics import body_path, height
from rtedit.synth import generate


def wait_processed(ctx, app, seconds: float = 40.0) -> None:
    """Let frames run until the worker's result for the current state is drawn (wall clock: a busy
    machine draws fewer frames per second); a clear failure when it never comes."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        ctx.yield_(1)
        if app.session.processed_is_current and not app.session.working and "main_pixels" in app.probe:
            return
    raise AssertionError(f"the editor's worker did not finish in {seconds:.0f} s (busy: {app.session.busy!r}, "
                         f"errors: {app.session.errors[-1:]})")


def screenshot(ctx, app) -> np.ndarray:
    """The window's pixels (rows from the top), read back on the GL thread."""
    app.probe.pop("screen", None)
    app.probe["want_screen"] = True
    for _ in range(30):
        ctx.yield_(1)
        if "screen" in app.probe:
            break
    app.probe["want_screen"] = False
    return app.probe["screen"].copy()


def show(ctx, window: str) -> None:
    """Bring a docked panel's tab to the front (widgets in hidden tabs cannot be driven)."""
    dock = next(w for w in hello_imgui.get_runner_params().docking_params.dockable_windows
                if w.label.split("###")[-1] == window)
    dock.focus_window_at_next_frame = True
    ctx.yield_(2)
    ctx.set_ref(dock.label)


def settle(ctx, app):
    app.ui.playback.playing = False
    app.ui.playback.time = 0.4
    wait_processed(ctx, app)
    ctx.yield_(3)


def bbox_change(before, after, screen):
    h, w = before.shape[:2]
    x0, y0 = np.clip(screen.min(axis=0).astype(int) - 10, 0, [w - 1, h - 1])
    x1, y1 = np.clip(screen.max(axis=0).astype(int) + 10, 0, [w - 1, h - 1])
    region = np.abs(before[y0:y1, x0:x1].astype(int) - after[y0:y1, x0:x1].astype(int))
    return float((region.max(axis=-1) > 30).mean())


def scenario_weight(ctx, app, out):
    s = app.session
    settle(ctx, app)
    style = s.suggested_components()[0]
    out["style"] = style
    before = app.probe["main_pixels"].copy()
    show(ctx, "Weights")
    ctx.item_input_value(f"**/scale {style + 1}", 0.0)
    for _ in range(2):
        ctx.yield_(1)
    out["weight_after"] = s.state.weights[style]
    gpu, cpu = app.probe["preview_gpu"], app.probe["preview_cpu"]
    h = height(s.results.model.data_.reference)
    out["gpu_cpu_error"] = float(np.abs(gpu - cpu).max() / h)
    # The CPU path computed here, independently of the track: E{x} + P A (w u' + o) + residual + root.
    preview = app.views.scenes.preview
    t = min(app.ui.playback.time * preview.fps, preview.n_frames - 1)
    w = np.array(s.state.weights)
    i = int(round(t))
    model = s.results.model
    x = model.mean_ + model.mixing_ @ (w * preview.sources[i]) + (model.data_.x - model.reconstruction())[i]
    ref = model.data_.reference
    root = body_path(ref)[i] * np.array([1, 0, 1])  # the pelvis's path, whichever joint carries it
    points = x.reshape(-1, 3)
    # Turned back to the file's facing about the prepared clip's first root position, then placed in its lane.
    clip = model.data_.clips[0]
    a = -float(np.broadcast_to(clip.turned_by, (clip.motion.n_frames,))[i])
    pivot = clip.motion.root_positions[0]
    turn = np.array([[np.cos(a), 0.0, -np.sin(a)], [0.0, 1.0, 0.0], [np.sin(a), 0.0, np.cos(a)]])
    expected = (points + root - pivot) @ turn + pivot + preview.offset
    out["independent_error"] = float(np.abs(gpu - expected).max() / h) if abs(t - i) < 1e-9 else None
    wait_processed(ctx, app)
    ctx.yield_(3)
    after = app.probe["main_pixels"]
    out["bbox_changed_share"] = bbox_change(before, after, app.probe["screen_result"])


def scenario_undo(ctx, app, out):
    s = app.session
    settle(ctx, app)
    initial = s.state
    initial_rot = np.array(s.results.processed.rotations)
    style = s.suggested_components()[0]
    show(ctx, "Weights")
    ctx.item_input_value(f"**/scale {style + 1}", 0.0)
    wait_processed(ctx, app)
    out["changed"] = s.state != initial and not np.array_equal(s.results.processed.rotations, initial_rot)
    ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.z)
    wait_processed(ctx, app)
    out["state_restored"] = s.state == initial
    out["motion_restored"] = bool(np.array_equal(s.results.processed.rotations, initial_rot))
    ctx.key_press(imgui.Key.mod_ctrl | imgui.Key.mod_shift | imgui.Key.z)
    wait_processed(ctx, app)
    out["redo_weight"] = s.state.weights[style]


def scenario_broken(ctx, app, out):
    s = app.session
    settle(ctx, app)
    model, motions = s.results.model, list(s.motions)
    broken = WORKDIR / "broken.bvh"
    broken.write_text("HIERARCHY\nROOT Hips\n{\n\tOFSET 0 0 0\n")
    show(ctx, "File")
    ctx.item_input_value("**/##open", str(broken))
    ctx.item_click("**/Open files")
    ctx.yield_(5)
    out["errors"] = list(s.errors)
    out["model_kept"] = s.results.model is model and all(a is b for a, b in zip(s.motions, motions))
    out["still_drawing"] = app.probe.get("frame", 0) > 0


def scenario_save(ctx, app, out):
    s = app.session
    settle(ctx, app)
    style = s.suggested_components()[0]
    out["style"] = style
    show(ctx, "Weights")
    ctx.item_input_value(f"**/scale {style + 1}", 0.4)
    wait_processed(ctx, app)
    out["weights"] = list(s.state.weights)
    project = str(WORKDIR / "saved.json")
    show(ctx, "File")
    ctx.item_input_value("**/##project", project)
    ctx.item_click("**/Save project")
    ctx.yield_(3)
    s.export(str(WORKDIR / "first.bvh"), force=True)
    out["saved"] = Path(project).exists()


def scenario_reopen(ctx, app, out):
    s = app.session
    wait_processed(ctx, app)
    s.export(str(WORKDIR / "second.bvh"), force=True)
    out["weights"] = list(s.state.weights)


def scenario_demo(ctx, app, out):
    s = app.session
    t0 = app.ui.playback.time
    for _ in range(30):
        ctx.yield_(1)
    out["playing"] = app.ui.playback.playing
    out["advanced"] = app.ui.playback.time > t0
    out["characters"] = len(app.views.scenes.main_views((64, 64))[0].tracks)
    out["transfer"] = s.state.transfer is not None
    out["processed"] = s.processed_is_current
    out["fps"] = app.ui.fps()


def scenario_drop(ctx, app, out):
    import threading

    import glfw
    from imgui_bundle import glfw_utils

    from xdnd import drop_files
    s = app.session
    settle(ctx, app)
    paths = []
    for style in ("walk", "run"):
        p = WORKDIR / f"dropped-{style}.bvh"
        write_bvh(generate(style), p)
        paths.append(str(p))
    xid = glfw.get_x11_window(glfw_utils.glfw_window_hello_imgui())

    def drop(files):
        done = {}
        worker = threading.Thread(target=lambda: done.update(ok=drop_files(xid, files)))
        worker.start()
        while worker.is_alive():
            ctx.yield_(1)
        ctx.yield_(3)
        return done.get("ok", False)

    out["finished"] = drop(paths)
    s.wait()
    wait_processed(ctx, app)
    out["names"] = list(s.names)
    out["paths"] = list(s.paths)
    out["components"] = s.results.model.n_components_ if s.results.model is not None else 0
    model = s.results.model
    broken = WORKDIR / "dropped-broken.bvh"
    broken.write_text("HIERARCHY\nROOT Hips\n{\n\tOFSET 0 0 0\n")
    out["broken_finished"] = drop([str(broken)])
    out["errors"] = list(s.errors)
    out["model_kept"] = s.results.model is model


def scenario_merge(ctx, app, out):
    s = app.session
    settle(ctx, app)
    before = s.results.processed.rotations.copy()
    show(ctx, "Edits")
    ctx.item_click("**/1##merge0")
    ctx.item_input_value("**/##mergeweights", "1")
    ctx.item_click("**/Merge ticked")  # one component ticked: refused
    ctx.item_click("**/4##merge3")
    ctx.item_click("**/Merge ticked")  # two ticked, one weight: refused
    ctx.yield_(2)
    out["refused_records"] = len(s.state.records)
    ctx.item_input_value("**/##mergeweights", "")
    ctx.item_click("**/Merge ticked")
    wait_processed(ctx, app)
    ctx.yield_(3)
    out["records"] = [r.to_dict() for r in s.state.records]
    out["titles"] = [v.title for v in app.views.scenes.grid]
    out["rotation_change"] = float(np.abs(s.results.processed.rotations - before).max())
    out["errors"] = list(s.errors)
    # The merged cell shows the motion of the sum of its members (Eq. 8).
    merged = app.views.scenes.grid[0].tracks[0]
    out["merged_mask"] = merged.mask.tolist()


def scenario_dialog(ctx, app, out):
    """Browse... opens the system dialog (zenity here); the editor keeps drawing while it is open."""
    import subprocess
    import threading
    s = app.session
    settle(ctx, app)
    path = WORKDIR / "from-dialog.bvh"
    write_bvh(generate("run"), path)
    show(ctx, "File")
    ctx.item_click("**/Browse...")
    frames_at_open = app.frames

    def pick():
        xdo = ["xdotool"]
        window = subprocess.run(["timeout", "30", *xdo, "search", "--sync", "--name", "Open motion"],
                                capture_output=True, text=True).stdout.split()[0]
        for args in (["windowfocus", "--sync", window], ["key", "ctrl+l"], ["type", "--delay", "10", str(path)],
                     ["key", "Return"]):
            subprocess.run(xdo + args, check=True)
            threading.Event().wait(0.4)

    worker = threading.Thread(target=pick)
    worker.start()
    while worker.is_alive():
        ctx.yield_(1)
    out["frames_while_open"] = app.frames - frames_at_open
    for _ in range(300):
        ctx.yield_(1)
        if s.names == ["from-dialog"]:
            break
    s.wait()
    out["names"] = list(s.names)
    out["paths"] = list(s.paths)
    out["errors"] = list(s.errors)


def scenario_swap(ctx, app, out):
    s = app.session
    settle(ctx, app)
    before = s.results.processed
    out["names_before"] = list(s.names)
    show(ctx, "Transfer")
    ctx.item_click("**/Swap A and B")
    ctx.yield_(2)
    s.wait()
    wait_processed(ctx, app)
    out["names"] = list(s.names)
    out["transfer"] = s.state.transfer.to_dict() if s.state.transfer else None
    out["frames"] = s.results.processed.n_frames
    out["base_frames"] = s.motions[0].n_frames
    out["before_frames"] = before.n_frames
    out["lean"] = s.results.transfer.figures["result"]["trunk_lean"]
    out["lean_base"] = s.results.transfer.figures["base"]["trunk_lean"]
    out["lean_style"] = s.results.transfer.figures["style"]["trunk_lean"]
    out["errors"] = list(s.errors)


def scenario_curves(ctx, app, out):
    """The joined clips' ranges are tinted bands behind the component curves."""
    s = app.session
    settle(ctx, app)
    show(ctx, "Curves")
    app.probe["want_screen"] = True
    ctx.yield_(3)
    screen, bands = app.probe["screen"], app.probe["clip_bands"]
    out["bands"] = bands
    out["ranges"] = [list(r) for r in s.results.model.data_.frame_ranges]
    colours = []
    for x0, y0, x1, y1 in bands:
        patch = screen[int(y0) + 18:int(y1) - 2, int(x0) + 2:int(x1) - 2].reshape(-1, 3)
        colours.append(np.median(patch, axis=0).tolist())
    out["band_colours"] = colours
    x0, y0, x1, y1 = bands[0]
    out["outside_colour"] = np.median(screen[int(y1) + 30:int(y1) + 34, int(x0):int(x1)].reshape(-1, 3), axis=0).tolist()


def scenario_redecompose(ctx, app, out):
    """Re-decompose with another k and representation: the old result stays until the new one is ready."""
    s = app.session
    settle(ctx, app)
    import threading
    old = s.results.model
    hold = threading.Event()  # keeps the one worker busy, as a slow machine would
    s._submit("held", hold.wait, lambda _: None)
    show(ctx, "Edits")
    ctx.combo_click("representation/quaternions")
    ctx.item_input_value("**/components", 4)
    ctx.item_click("**/Re-decompose")
    ctx.yield_(3)
    out["old_kept_while_working"] = s.working and s.results.model is old and app.views.scenes.grid != []
    hold.set()
    s.wait()
    wait_processed(ctx, app)
    ctx.yield_(3)
    model = s.results.model
    out["representation"] = model.data_.representation
    out["k"] = model.n_components_
    out["weights"] = len(s.state.weights)
    out["processed"] = s.processed_is_current and s.results.processed is not None
    out["errors"] = list(s.errors)


WORKDIR = Path(".")


def walk_and_sneak(workdir: Path) -> list[str]:
    """The built-in walk and sneak as BVH files in ``workdir`` (written once), base first."""
    paths = []
    for style in ("walk", "sneak"):
        p = workdir / f"{style}.bvh"
        if not p.exists():
            write_bvh(generate(style), p)
        paths.append(str(p))
    return paths


def main() -> None:
    global WORKDIR
    name, workdir = sys.argv[1], Path(sys.argv[2])
    WORKDIR = workdir
    out: dict = {}
    if name in ("save", "reopen", "broken", "crash"):
        paths = walk_and_sneak(workdir)
        session = Session(autosave=name == "crash")
        if name == "reopen":
            session.load_project(str(workdir / "saved.json"))
        else:
            session.open_files(paths)
            session.wait()
            from rtedit.edit.transfer import TransferSpec
            session.set_transfer(TransferSpec())
            session.set_baseline()  # the scenario's set-up, not an edit the editor should ask about
            session.wait()
    elif name == "recover":
        session = Session()
    else:
        session = demo_session()
    size = (1280, 800)

    func = globals().get(f"scenario_{name}")
    if "." in name:  # MODULE.NAME: a scenario of gui_scenarios_MODULE.py, in a session it may make
        import importlib
        module, short = name.split(".", 1)
        mod = importlib.import_module(f"gui_scenarios_{module}")
        func = getattr(mod, f"scenario_{short}")
        session = getattr(mod, "make_session", lambda _name, _workdir: session)(short, workdir)
        size = getattr(mod, "SIZES", {}).get(short, size)

    def test(ctx, app):
        try:
            func(ctx, app, out)
        except Exception as e:  # reported to pytest through the JSON
            out["exception"] = f"{type(e).__name__}: {e}"
        hello_imgui.get_runner_params().app_shall_exit = True

    run(session, test=test, size=size)
    (workdir / f"{name}.json").write_text(json.dumps(out, default=float))


def scenario_video(ctx, app, out):
    settle(ctx, app)
    path = WORKDIR / "from_editor.gif"
    show(ctx, "File")
    ctx.item_input_value("**/##export", str(path))
    ctx.item_click("**/Export")
    for _ in range(2000):
        ctx.yield_(1)
        if app.ui.video is None:
            break
    out["exists"] = path.exists()
    out["errors"] = list(app.session.errors)
    out["still_playing_ui"] = app.frames > 0



def scenario_crash(ctx, app, out):
    s = app.session
    settle(ctx, app)
    show(ctx, "Weights")
    ctx.item_input_value("**/scale 3", 0.25)
    ctx.yield_(3)
    (WORKDIR / "crash.json").write_text(json.dumps({"weights": list(s.state.weights)}))
    import os
    os._exit(3)  # a crash: no clean exit, the recovery file stays


def scenario_recover(ctx, app, out):
    s = app.session
    ctx.yield_(5)
    out["offered"] = app.ui.recovery_offered
    ctx.item_click("//Recover unsaved work?/Recover")
    wait_processed(ctx, app)
    out["weights"] = list(s.state.weights)
    out["paths"] = list(s.paths)



def scenario_project(ctx, app, out):
    s = app.session
    settle(ctx, app)
    other = WORKDIR / "walk_seed5.bvh"
    write_bvh(generate("walk", seed=5), other)
    model = s.results.model
    show(ctx, "Edits")
    ctx.item_input_value("**/##projectmotion", str(other))
    ctx.item_click("**/Project into model")
    wait_processed(ctx, app)
    from rtedit.decompose.project_into import project_into
    from rtedit.io import load
    expected = project_into(model, load(other)).sources_
    out["sources_match"] = bool(np.allclose(s.results.model.sources_, expected))
    out["frames"] = s.results.processed.n_frames
    out["expected_frames"] = generate("walk", seed=5).n_frames
    out["errors"] = list(s.errors)


def scenario_copyadd(ctx, app, out):
    s = app.session
    settle(ctx, app)
    from rtedit.decompose import MotionICA, join
    from rtedit.decompose.model_file import save_model
    path = WORKDIR / "run_model.npz"
    save_model(MotionICA(3).fit(join([generate("run")])), path, force=True)
    before = np.array(s.results.processed.rotations)
    show(ctx, "Edits")
    ctx.item_input_value("**/##copymodel", str(path))
    ctx.item_input_value("**/##copycomp", 2)
    ctx.item_click("**/Copy and add")
    wait_processed(ctx, app)
    out["records"] = [r.op for r in s.state.records]
    out["changed"] = not np.array_equal(s.results.processed.rotations, before)
    ctx.item_input_value("**/##copycomp", 9)
    ctx.item_click("**/Copy and add")
    ctx.yield_(3)
    out["errors"] = list(s.errors)


if __name__ == "__main__":
    main()
