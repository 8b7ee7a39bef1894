"""The main view's status line says what the result is and what the worker is doing (no window needed)."""

from __future__ import annotations

import threading

from rtedit.app.actions import status_text
from rtedit.app.session import Session
from rtedit.app.ui_state import UiState
from rtedit.edit.settings import Decomposition
from rtedit.edit.transfer import TransferSpec
from rtedit.synth import generate


def test_status_follows_the_worker(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path))
    s, ui = Session(autosave=False), UiState()
    s.open_motions([generate("walk"), generate("sneak")], ["walk", "sneak"])
    s.wait()
    assert status_text(s, ui) == "result: processed (what Export writes)"
    hold = threading.Event()
    s._submit("held", hold.wait, lambda _: None)  # keep the worker busy so the next job is seen queued
    s.redecompose(Decomposition(n_components=4))
    s.poll()
    assert s.busy == "held"
    hold.set()
    while s.busy in ("held", ""):
        s.poll()
    assert s.busy == "decomposing" and status_text(s, ui) == "result: the previous decomposition's preview (decomposing...)"
    s.wait()
    s.set_transfer(TransferSpec(amount=0.3))
    ui.playback.animate_amount = True
    assert status_text(s, ui) == "result: preview, lambda animated (Export writes lambda 0.30)"
    s.close()
