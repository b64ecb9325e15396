"""The PackML state machine (ISA-TR88.00.02, OPC 30050) as a table: states, commands, unit modes.

The numbers are TR88's (and PLCopen's ``E_PMLState`` / ``E_PMLCommand``), the ones a PLC or MES
reads in ``StateCurrent``.  :data:`TRANSITIONS` says which command leads from which state to which;
a command missing from a state's row is refused (:func:`refusal` says why).  The acting states
(Starting, Completing, Resetting, Holding, Unholding, Suspending, Unsuspending, Clearing, Stopping,
Aborting) end by themselves when their work is done ("state complete") in :data:`STATE_COMPLETE`.
Three transitions come from the cell itself, not from a command (:data:`CAUSED`): Execute to
Suspending when a cause outside the cell appears (starved, blocked), Suspended to Unsuspending when
it clears, and Execute to Holding for a cause inside it (an item it cannot pick), as TR88 says.

Unit modes (TR88: 1 Produce, 2 Maintenance, 3 Manual) narrow the table: orders run in Produce
only, so Start is refused in the other two, and Manual has no Hold or Suspend.  The mode may change
only where the cell stands still (:data:`MODE_CHANGE_STATES`).
"""

from __future__ import annotations

import enum


class State(enum.IntEnum):
    """PackML states, TR88's numbers."""

    UNDEFINED = 0
    CLEARING = 1
    STOPPED = 2
    STARTING = 3
    IDLE = 4
    SUSPENDED = 5
    EXECUTE = 6
    STOPPING = 7
    ABORTING = 8
    ABORTED = 9
    HOLDING = 10
    HELD = 11
    UNHOLDING = 12
    SUSPENDING = 13
    UNSUSPENDING = 14
    RESETTING = 15
    COMPLETING = 16
    COMPLETE = 17

    @property
    def label(self) -> str:
        """The state's name as PackML writes it ("Execute", "Held")."""
        return self.name.capitalize()


class Command(enum.IntEnum):
    """PackML commands, TR88's numbers."""

    RESET = 1
    START = 2
    STOP = 3
    HOLD = 4
    UNHOLD = 5
    SUSPEND = 6
    UNSUSPEND = 7
    ABORT = 8
    CLEAR = 9

    @property
    def label(self) -> str:
        return self.name.capitalize()


class UnitMode(enum.IntEnum):
    """PackML unit modes, TR88's numbers."""

    PRODUCE = 1
    MAINTENANCE = 2
    MANUAL = 3

    @property
    def label(self) -> str:
        return self.name.capitalize()


S, C = State, Command

#: Acting states and the state each ends in when its work is done.
STATE_COMPLETE: dict[State, State] = {
    S.CLEARING: S.STOPPED, S.STARTING: S.EXECUTE, S.STOPPING: S.STOPPED, S.ABORTING: S.ABORTED,
    S.HOLDING: S.HELD, S.UNHOLDING: S.EXECUTE, S.SUSPENDING: S.SUSPENDED, S.UNSUSPENDING: S.EXECUTE,
    S.RESETTING: S.IDLE, S.COMPLETING: S.COMPLETE,
}

#: Where Stop is refused, and where Abort is (TR88): everywhere else they apply.
_NO_STOP = {S.STOPPED, S.STOPPING, S.ABORTING, S.ABORTED, S.CLEARING}
_NO_ABORT = {S.ABORTING, S.ABORTED}

#: The commands that are not Stop or Abort, per state.
_OWN: dict[State, dict[Command, State]] = {
    S.STOPPED: {C.RESET: S.RESETTING},
    S.IDLE: {C.START: S.STARTING},
    S.EXECUTE: {C.HOLD: S.HOLDING, C.SUSPEND: S.SUSPENDING},
    S.HELD: {C.UNHOLD: S.UNHOLDING},
    S.SUSPENDED: {C.UNSUSPEND: S.UNSUSPENDING},
    S.COMPLETE: {C.RESET: S.RESETTING},
    S.ABORTED: {C.CLEAR: S.CLEARING},
}

#: (state, command) -> the state the command leads to; a pair missing here is refused.
TRANSITIONS: dict[tuple[State, Command], State] = {}
for _state in S:
    if _state is S.UNDEFINED:
        continue
    for _command, _target in _OWN.get(_state, {}).items():
        TRANSITIONS[(_state, _command)] = _target
    if _state not in _NO_STOP:
        TRANSITIONS[(_state, C.STOP)] = S.STOPPING
    if _state not in _NO_ABORT:
        TRANSITIONS[(_state, C.ABORT)] = S.ABORTING

#: Transitions the cell makes itself (the cause, the state it is taken from, where it leads).
CAUSED: dict[str, tuple[State, State]] = {
    "external cause appeared": (S.EXECUTE, S.SUSPENDING),  # starved, blocked
    "external cause cleared": (S.SUSPENDED, S.UNSUSPENDING),
    "internal cause": (S.EXECUTE, S.HOLDING),  # an item handed to the operator, a fault of the tree
    "orders done": (S.EXECUTE, S.COMPLETING),
}

#: Commands each unit mode refuses, and why.
MODE_REFUSES: dict[UnitMode, dict[Command, str]] = {
    UnitMode.PRODUCE: {},
    UnitMode.MAINTENANCE: {C.START: "orders run in Produce mode only (the unit mode is Maintenance)"},
    UnitMode.MANUAL: {
        C.START: "orders run in Produce mode only (the unit mode is Manual)",
        C.HOLD: "Manual mode has no Hold",
        C.SUSPEND: "Manual mode has no Suspend",
    },
}

#: States in which the unit mode may change (the cell stands still).
MODE_CHANGE_STATES = frozenset({S.STOPPED, S.IDLE, S.ABORTED, S.COMPLETE})


def refusal(state: State, command: Command, mode: UnitMode = UnitMode.PRODUCE) -> str | None:
    """Why ``command`` is not allowed in ``state`` under ``mode``, or None when it is."""
    if (state, command) not in TRANSITIONS:
        allowed = ", ".join(c.label for s, c in TRANSITIONS if s is state) or "none"
        return f"{command.label} is not allowed in {state.label} (allowed there: {allowed})"
    return MODE_REFUSES[mode].get(command)


def target(state: State, command: Command) -> State:
    """The state ``command`` leads to from ``state`` (KeyError where it is refused)."""
    return TRANSITIONS[(state, command)]
