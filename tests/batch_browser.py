"""A page opened in real headless Chromium, driven over the DevTools protocol on a pipe.

Chromium started with ``--remote-debugging-pipe`` reads protocol messages
(JSON, each ended by a NUL byte) on its file descriptor 3 and writes on 4, so
no websocket library is needed. :func:`check_page` loads a file, collects every
console error, uncaught exception and failed load, reads each image's
``naturalWidth`` from the DOM and takes a screenshot.
"""

from __future__ import annotations

import base64
import fcntl
import json
import os
import select
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"


@dataclass
class PageReport:
    """What the browser saw: ``errors`` (console errors, exceptions, failed loads) and ``images``,
    one ``(src, complete, naturalWidth)`` per ``<img>``."""

    errors: list = field(default_factory=list)
    images: list = field(default_factory=list)
    title: str = ""


class _DevTools:
    def __init__(self, proc, write_fd: int, read_fd: int):
        self.proc, self.w, self.r = proc, write_fd, read_fd
        self.buffer, self.next_id, self.events = b"", 0, []

    def _read_message(self, deadline: float) -> dict:
        while b"\0" not in self.buffer:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([self.r], [], [], left)[0]:
                raise TimeoutError("Chromium did not answer in time")
            chunk = os.read(self.r, 1 << 20)
            if not chunk:
                raise RuntimeError("Chromium closed the DevTools pipe")
            self.buffer += chunk
        message, _, self.buffer = self.buffer.partition(b"\0")
        return json.loads(message)

    def send(self, method: str, params: dict | None = None, session: str | None = None, timeout: float = 20.0):
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self.w, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            reply = self._read_message(deadline)
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_for(self, method: str, timeout: float = 20.0) -> dict:
        deadline = time.monotonic() + timeout
        for i, e in enumerate(self.events):
            if e.get("method") == method:
                return self.events.pop(i)
        while True:
            e = self._read_message(deadline)
            if e.get("method") == method:
                return e
            self.events.append(e)


def _high(fd: int) -> int:
    """A copy of ``fd`` numbered 10 or above (so that moving it onto 3 or 4 in the child clobbers nothing)."""
    copy = fcntl.fcntl(fd, fcntl.F_DUPFD, 10)
    os.close(fd)
    return copy


def _errors(events: list) -> list:
    out = []
    for e in events:
        m, p = e.get("method"), e.get("params", {})
        if m == "Runtime.exceptionThrown":
            d = p["exceptionDetails"]
            out.append(f"exception: {d.get('exception', {}).get('description') or d.get('text')}")
        elif m == "Runtime.consoleAPICalled" and p.get("type") == "error":
            out.append("console.error: " + " ".join(str(a.get("value", a.get("description"))) for a in p["args"]))
        elif m == "Log.entryAdded" and p["entry"].get("level") == "error":
            out.append(f"log: {p['entry'].get('text')} {p['entry'].get('url', '')}".strip())
    return out


def check_page(page: Path, screenshot: Path, size: tuple = (1200, 900), timeout: float = 30.0) -> PageReport:
    """Open ``page`` (a local file) in headless Chromium, wait for its load event, and report."""
    to_chrome_r, to_chrome_w = (_high(fd) for fd in os.pipe())
    from_chrome_r, from_chrome_w = (_high(fd) for fd in os.pipe())

    def child_fds():
        os.dup2(to_chrome_r, 3)
        os.dup2(from_chrome_w, 4)

    profile = tempfile.mkdtemp(prefix="rtedit-chromium-")
    proc = subprocess.Popen([CHROMIUM, "--headless", "--remote-debugging-pipe", "--no-sandbox", "--disable-gpu",
                             "--no-first-run", "--disable-extensions", f"--user-data-dir={profile}",
                             "--allow-file-access-from-files", "about:blank"],
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            pass_fds=(3, 4), preexec_fn=child_fds)
    os.close(to_chrome_r)
    os.close(from_chrome_w)
    tools = _DevTools(proc, to_chrome_w, from_chrome_r)
    report = PageReport()
    try:
        target = tools.send("Target.createTarget", {"url": "about:blank"}, timeout=timeout)["targetId"]
        session = tools.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Runtime", "Log", "Page"):
            tools.send(f"{domain}.enable", session=session)
        tools.send("Emulation.setDeviceMetricsOverride", {"width": size[0], "height": size[1],
                                                          "deviceScaleFactor": 1, "mobile": False}, session)
        tools.send("Page.navigate", {"url": Path(page).resolve().as_uri()}, session)
        tools.wait_for("Page.loadEventFired", timeout)
        images = tools.send("Runtime.evaluate", {
            "expression": "JSON.stringify([...document.images].map(i => [i.getAttribute('src'), i.complete, "
                          "i.naturalWidth]))", "returnByValue": True}, session)
        report.images = [tuple(x) for x in json.loads(images["result"]["value"])]
        report.title = tools.send("Runtime.evaluate", {"expression": "document.title", "returnByValue": True},
                                  session)["result"]["value"]
        shot = tools.send("Page.captureScreenshot", {"format": "png"}, session)
        Path(screenshot).write_bytes(base64.b64decode(shot["data"]))
        report.errors = _errors(tools.events)
    finally:
        try:
            tools.send("Browser.close", timeout=5)
        except (RuntimeError, TimeoutError, OSError):
            pass
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        os.close(to_chrome_w)
        os.close(from_chrome_r)
        shutil.rmtree(profile, ignore_errors=True)
    return report
