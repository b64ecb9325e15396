"""The executors: inline finishes at submit; the thread one returns at once, delivers the result or
the exception later, and a cancelled job delivers nothing and leaves no thread behind."""

from __future__ import annotations

import threading
import time

import pytest

from skills.executor import InlineExecutor, JobCancelled, ThreadExecutor


def test_inline_runs_the_job_inside_submit():
    calls = []
    handle = InlineExecutor().submit(lambda: calls.append(1) or 42, name="answer")
    assert calls == [1] and handle.done() and handle.result() == 42


def test_inline_hands_the_exception_to_result():
    def fail():
        raise ValueError("bad frame")

    handle = InlineExecutor().submit(fail)
    assert handle.done()
    with pytest.raises(ValueError, match="bad frame"):
        handle.result()


def test_thread_submit_returns_before_a_slow_job_ends():
    executor = ThreadExecutor()
    gate = threading.Event()
    started = time.perf_counter()
    handle = executor.submit(lambda: gate.wait(5.0) and "done", name="slow")
    assert time.perf_counter() - started < 2.0  # far under the job's 5 s: submit did not wait for it
    assert not handle.done()
    with pytest.raises(TimeoutError):
        handle.result()
    assert executor.running() == ["slow"]
    gate.set()
    assert handle.result(timeout=5.0) == "done"
    assert handle.done() and handle.finished >= handle.submitted


def test_thread_exception_is_raised_by_result():
    def fail():
        raise RuntimeError("camera timed out")

    handle = ThreadExecutor().submit(fail)
    assert handle.wait(5.0)
    with pytest.raises(RuntimeError, match="camera timed out"):
        handle.result()


def test_cancelled_job_delivers_nothing_and_its_thread_exits():
    executor = ThreadExecutor()
    gate = threading.Event()
    effects = []
    handle = executor.submit(lambda: gate.wait(5.0) and effects.append("ran") or "result", name="slow")
    handle.cancel()
    assert handle.done() and handle.cancelled
    with pytest.raises(JobCancelled):
        handle.result()
    gate.set()
    assert handle.wait(5.0)
    with pytest.raises(JobCancelled):  # the job ended, still nothing delivered
        handle.result()
    deadline = time.monotonic() + 5.0
    while executor.threads() and time.monotonic() < deadline:
        time.sleep(0.01)
    assert executor.threads() == [] and executor.running() == []
    assert not any(t.name.startswith("pickcell-job") for t in threading.enumerate())


def test_shutdown_waits_for_running_jobs():
    executor = ThreadExecutor()
    handles = [executor.submit(lambda: time.sleep(0.1), name=f"job{i}") for i in range(3)]
    executor.shutdown(timeout=5.0)
    assert executor.threads() == []
    assert all(h.cancelled for h in handles)


def test_thread_jobs_run_one_at_a_time_in_order_and_a_cancelled_waiting_job_never_runs():
    executor = ThreadExecutor()
    gate = threading.Event()
    order = []
    first = executor.submit(lambda: gate.wait(5.0) and order.append("first"), name="first")
    skipped = executor.submit(lambda: order.append("skipped"), name="skipped")
    second = executor.submit(lambda: order.append("second") or "second", name="second")
    skipped.cancel()
    time.sleep(0.05)
    assert order == [] and not second.done()  # waits for the first, not beside it
    gate.set()
    assert second.result(timeout=5.0) == "second"
    assert first.wait(5.0) and skipped.wait(5.0)
    assert order == ["first", "second"]


def test_one_worker_serves_every_job_and_ends_when_the_queue_is_empty():
    executor = ThreadExecutor()
    gate = threading.Event()
    workers = []
    first = executor.submit(lambda: gate.wait(5.0), name="first")
    rest = [executor.submit(lambda: workers.append(threading.current_thread()), name=f"job{i}") for i in range(20)]
    assert executor.running() == ["first", *(f"job{i}" for i in range(20))]
    assert len(executor.threads()) == 1  # twenty-one jobs, one thread
    gate.set()
    assert all(h.wait(5.0) for h in (first, *rest))
    assert len(set(workers)) == 1
    deadline = time.monotonic() + 5.0
    while executor.threads() and time.monotonic() < deadline:
        time.sleep(0.01)
    assert executor.threads() == [] and executor.running() == []
    assert executor.submit(lambda: "again", name="later").result(timeout=5.0) == "again"  # a fresh worker


def test_a_cancelled_waiting_job_leaves_running_and_shutdown_runs_no_waiting_job():
    executor = ThreadExecutor()
    gate, started = threading.Event(), threading.Event()
    ran = []
    busy = executor.submit(lambda: started.set() or (gate.wait(5.0) and ran.append("busy")), name="busy")
    waiting = [executor.submit(lambda i=i: ran.append(i), name=f"w{i}") for i in range(3)]
    waiting[1].cancel()
    assert executor.running() == ["busy", "w0", "w2"]
    assert started.wait(5.0), "the worker takes the first job"  # (a loaded machine may not have started it yet)
    threading.Timer(0.2, gate.set).start()  # the busy job ends while shutdown waits for it
    executor.shutdown(timeout=5.0)  # cancels every job; the one under way runs to its end, no other runs
    assert executor.threads() == []
    assert all(h.cancelled for h in (busy, *waiting))
    assert ran == ["busy"]
