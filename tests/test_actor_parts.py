"""The actor base's two pieces of bookkeeping on their own: the inbox (a command is never dropped, only
droppable data is, oldest first) and the dead-man watch of the actors one depends on."""
from __future__ import annotations

import asyncio

from vta_runtime.actor import Inbox, PeerWatch


async def test_inbox_serves_commands_first_and_drops_only_the_oldest_droppable_data():
    box = Inbox(lossy_limit=3)
    for i in range(5):
        box.put("state", i, droppable=True)
    box.put("plan", "go", droppable=False)
    assert len(box) == 4 and box.dropped == 2
    assert await box.get() == ("plan", "go")  # the command before any data, though it came last
    assert [await box.get() for _ in range(3)] == [("state", 2), ("state", 3), ("state", 4)]
    waiter = asyncio.ensure_future(box.get())  # empty: get waits for the next message
    await asyncio.sleep(0.01)
    assert not waiter.done()
    box.put("stop", "now", droppable=False)
    assert await asyncio.wait_for(waiter, 1.0) == ("stop", "now")
    box.put("a", 1, droppable=False)
    box.put("b", 2, droppable=True)
    assert box.clear() == 2 and len(box) == 0


def test_peer_watch_silence_vanishing_restart_and_goodbye():
    w = PeerWatch(["controller", "intent"], timeout_s=2.5)
    assert w.check(100.0) == ([], [])  # never seen: not started, not lost
    assert not w.seen("mic", 100.0, "m1")  # not watched: ignored
    w.seen("controller", 100.0, "c1")
    w.seen("intent", 100.0, "i1")
    assert w.check(102.0) == ([], [])
    w.seen("intent", 102.0, "i1")
    assert w.check(103.0) == (["controller"], [])  # silent for more than 2.5 s
    assert w.check(103.5) == ([], [])  # lost once, not again
    assert w.lost == {"controller"}
    w.seen("controller", 104.0, "c1")
    assert w.check(104.1) == ([], ["controller"])  # its heartbeat is back
    assert w.seen("controller", 104.2, "c2")  # a new incarnation: it restarted, whatever it ran is gone
    assert w.vanished("intent") and not w.vanished("intent")  # its token went: lost at once, news once
    assert "intent" in w.lost
    assert w.check(104.3) == ([], [])  # back only with a fresh heartbeat
    assert w.left("controller") and not w.left("controller")  # a goodbye: forgotten, not lost
    assert w.check(200.0) == ([], [])
    assert w.lost == {"intent"}
