"""The cell's request box: posted from any thread, served in order by the ticking thread."""

from __future__ import annotations

import threading

import pytest

from cell.requests import REQUEST_KINDS, RequestBox


def test_the_ticking_thread_serves_at_once_between_ticks_and_others_wait_for_a_tick():
    box = RequestBox()
    assert box.post("pause")  # the owner, between ticks: serve now
    box.ticking = True
    assert not box.post("resume")  # inside a tick: at its end
    box.ticking = False
    answers = []
    other = threading.Thread(target=lambda: answers.append(box.post("stop", "from a host")))
    other.start()
    other.join()
    assert answers == [False] and box.attention

    served = []
    handlers = {kind: (lambda reason, kind=kind: served.append((kind, reason))) for kind in REQUEST_KINDS}
    assert not box.serve(handlers, holding=lambda: True)  # paused or done: no tick, attention stays
    assert served == [("pause", ""), ("resume", ""), ("stop", "from a host")] and box.attention
    assert box.serve(handlers, holding=lambda: False) and not box.attention
    assert len(served) == 3


def test_a_request_a_handler_posts_waits_for_the_next_serve_and_unknown_kinds_are_refused():
    box = RequestBox()
    served = []
    handlers = {kind: served.append for kind in REQUEST_KINDS}
    handlers["stop"] = lambda reason: (served.append(reason), box.post("pause"))
    box.post("stop", "first")
    assert not box.serve(handlers, holding=lambda: False)  # the pause a handler posted is pending
    assert served == ["first"] and box.attention
    assert box.serve(handlers, holding=lambda: False) and served == ["first", ""]
    with pytest.raises(ValueError, match="unknown request 'cancel'"):
        box.post("cancel")
    box.attend()
    assert box.attention
