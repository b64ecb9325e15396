"""The PackML state table against TR88's rules (pure: no cell)."""

from __future__ import annotations

import pytest

from cell.line.states import (
    MODE_CHANGE_STATES,
    STATE_COMPLETE,
    TRANSITIONS,
    Command,
    State,
    UnitMode,
    refusal,
    target,
)

ACTING = {State.CLEARING, State.STARTING, State.STOPPING, State.ABORTING, State.HOLDING, State.UNHOLDING,
          State.SUSPENDING, State.UNSUSPENDING, State.RESETTING, State.COMPLETING}
REAL = [s for s in State if s is not State.UNDEFINED]


def test_the_numbers_are_tr88s():
    assert [(s.label, int(s)) for s in REAL] == [
        ("Clearing", 1), ("Stopped", 2), ("Starting", 3), ("Idle", 4), ("Suspended", 5), ("Execute", 6),
        ("Stopping", 7), ("Aborting", 8), ("Aborted", 9), ("Holding", 10), ("Held", 11), ("Unholding", 12),
        ("Suspending", 13), ("Unsuspending", 14), ("Resetting", 15), ("Completing", 16), ("Complete", 17)]
    assert [int(c) for c in Command] == list(range(1, 10))
    assert [(m.label, int(m)) for m in UnitMode] == [("Produce", 1), ("Maintenance", 2), ("Manual", 3)]


def test_every_acting_state_ends_by_itself_and_only_those():
    assert set(STATE_COMPLETE) == ACTING
    assert STATE_COMPLETE[State.HOLDING] is State.HELD and STATE_COMPLETE[State.ABORTING] is State.ABORTED
    assert STATE_COMPLETE[State.CLEARING] is State.STOPPED and STATE_COMPLETE[State.RESETTING] is State.IDLE


@pytest.mark.parametrize("state", REAL, ids=lambda s: s.label)
def test_stop_abort_and_clear_where_tr88_allows_them(state):
    assert ((state, Command.STOP) in TRANSITIONS) == (
        state not in {State.STOPPED, State.STOPPING, State.ABORTING, State.ABORTED, State.CLEARING})
    assert ((state, Command.ABORT) in TRANSITIONS) == (state not in {State.ABORTING, State.ABORTED})
    assert ((state, Command.CLEAR) in TRANSITIONS) == (state is State.ABORTED)


def test_the_state_commands():
    own = {(s, c): t for (s, c), t in TRANSITIONS.items() if c not in (Command.STOP, Command.ABORT)}
    assert own == {
        (State.STOPPED, Command.RESET): State.RESETTING, (State.COMPLETE, Command.RESET): State.RESETTING,
        (State.IDLE, Command.START): State.STARTING, (State.EXECUTE, Command.HOLD): State.HOLDING,
        (State.EXECUTE, Command.SUSPEND): State.SUSPENDING, (State.HELD, Command.UNHOLD): State.UNHOLDING,
        (State.SUSPENDED, Command.UNSUSPEND): State.UNSUSPENDING, (State.ABORTED, Command.CLEAR): State.CLEARING}
    assert all(t is State.STOPPING for (s, c), t in TRANSITIONS.items() if c is Command.STOP)
    assert all(t is State.ABORTING for (s, c), t in TRANSITIONS.items() if c is Command.ABORT)


def test_a_refusal_names_the_command_the_state_and_what_is_allowed():
    why = refusal(State.IDLE, Command.HOLD)
    assert why == "Hold is not allowed in Idle (allowed there: Start, Stop, Abort)"
    assert refusal(State.IDLE, Command.START) is None
    with pytest.raises(KeyError):
        target(State.IDLE, Command.HOLD)


def test_unit_modes_narrow_the_table():
    assert refusal(State.IDLE, Command.START, UnitMode.MAINTENANCE).startswith("orders run in Produce mode only")
    assert refusal(State.EXECUTE, Command.HOLD, UnitMode.MANUAL) == "Manual mode has no Hold"
    assert refusal(State.EXECUTE, Command.STOP, UnitMode.MANUAL) is None
    assert MODE_CHANGE_STATES == {State.STOPPED, State.IDLE, State.ABORTED, State.COMPLETE}
