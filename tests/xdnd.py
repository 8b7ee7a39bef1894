"""A minimal XDND drag source (version 5) for tests: drops files on an X window.

It speaks the protocol a file manager speaks (XdndEnter, XdndPosition,
XdndDrop, then serves the ``text/uri-list`` selection the target asks for),
so the application's real drop handling (GLFW's) receives the files.
"""

from __future__ import annotations

import time
from pathlib import Path
from urllib.parse import quote

from Xlib import X, display
from Xlib.protocol import event

VERSION = 5


def drop_files(target_xid: int, paths: list[str], position=(200, 200), timeout: float = 10.0) -> bool:
    """Drop ``paths`` on the window ``target_xid``; True once the target reports XdndFinished."""
    d = display.Display()
    atom = d.intern_atom
    uri_list = atom("text/uri-list")
    selection = atom("XdndSelection")
    source = d.screen().root.create_window(0, 0, 1, 1, 0, X.CopyFromParent)
    source.set_selection_owner(selection, X.CurrentTime)
    target = d.create_resource_object("window", target_xid)
    payload = "".join(f"file://{quote(str(Path(p).resolve()))}\r\n" for p in paths).encode()

    def send(kind: str, *longs: int) -> None:
        data = [source.id, *longs] + [0] * (4 - len(longs))
        target.send_event(event.ClientMessage(window=target, client_type=atom(kind), data=(32, data)), event_mask=0)
        d.flush()

    send("XdndEnter", VERSION << 24, uri_list)
    send("XdndPosition", 0, (position[0] << 16) | position[1], X.CurrentTime, atom("XdndActionCopy"))
    deadline = time.monotonic() + timeout
    dropped = finished = False
    while time.monotonic() < deadline and not finished:
        if not d.pending_events():
            time.sleep(0.01)
            continue
        ev = d.next_event()
        if ev.type == X.ClientMessage and ev.client_type == atom("XdndStatus") and not dropped:
            dropped = True
            send("XdndDrop", 0, X.CurrentTime)
        elif ev.type == X.SelectionRequest:
            ev.requestor.change_property(ev.property, ev.target, 8, payload)
            ev.requestor.send_event(event.SelectionNotify(time=ev.time, requestor=ev.requestor, selection=ev.selection,
                                                         target=ev.target, property=ev.property))
            d.flush()
        elif ev.type == X.ClientMessage and ev.client_type == atom("XdndFinished"):
            finished = True
    source.destroy()
    d.close()
    return finished
