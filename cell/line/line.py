"""The line above the cell: orders, the PackML state machine, supply, bins and hand-offs over one Cell.

A :class:`Line` owns one :class:`~cell.cell.Cell` (built with the line's tree,
:func:`cell.line.tree.line_tree`) and everything a plant floor asks of it:

- an :class:`~cell.line.orders.OrderBook`: orders are stored, the first not ended is worked on;
  between passes the Line sets the cell's goal to the classes that order still needs and can place
  (the sort rule to their lines' bins), credits each ``placed`` event to the order's line, and ends
  the order Completed when every line is picked;
- the PackML state machine of :mod:`cell.line.states`, driving the cell: Execute ticks the tree;
  Holding brakes and holds without dropping anything (``Cell.pause``); Stopping, Suspending and
  Completing let the operation under way end (the object in the air reaches its bin) and then
  hold the cell between passes; Aborting brakes at once (``Cell.interrupt``); Clearing hands an
  object still in the hand to the operator; Resetting homes the arm;
- the causes it sees itself: *starved* (the tree found nothing the order needs in the workspace)
  and *blocked* (every open line's bin is full) suspend the cell, and it resumes by itself when the
  cause clears (a tote arrived, a bin was emptied, the order changed); an object it gives up on is
  *handed off*: reported, and the cell is Held until the operator confirms the hand-off and
  Unholds it;
- counters per class (placed, handed off), the pick rate, the reason of the last stop, warnings.

**Threads.**  Everything that touches the cell runs on one thread, the *ticking thread*, in
:meth:`step` (a host's own loop, :meth:`run_until`, or :meth:`run_in_thread`).  Commands
(:meth:`command`, :meth:`store`, :meth:`empty_bin`, ...) may come from any thread: each is checked
and takes effect in the line's state at once, under a lock held for microseconds, or is refused
with a :class:`~cell.line.orders.LineError` and changes nothing; what it asks of the cell is done
by the ticking thread at its next step.  :meth:`status` is a consistent snapshot for any thread.
So no caller can stall the cell, and the cell never waits for a caller.

Every command an adapter offers (OPC UA: :mod:`cell.line.opcua_server`) is one of these methods, so
a Python host and a PLC get the same behaviour.
"""

from __future__ import annotations

import collections
import math
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from behaviours.base import leave_hand_safe
from behaviours.goal import Goal
from cell.backends import build_backend
from cell.cell import STILL_SPEED, Cell
from cell.errors import UserError
from cell.line.orders import LineError, Order, OrderBook, OrderLine, OrderState
from cell.line.states import MODE_CHANGE_STATES, Command, State, UnitMode, refusal, target
from cell.line.supply import SimSupply
from cell.line.tree import line_tree
from cell.scenario import Scenario, load_scenario
from robots.objects import CLASS_COLOURS
from skills.clocked_executor import ClockedExecutor
from skills.steps import Step, StepStatus

#: The pick rate (``CurMachSpeed``) is taken over this many of the latest placements ...
RATE_WINDOW = 10
#: ... and is 0 once the latest is older than this, s.
RATE_STALE_S = 60.0
#: Line events kept for :meth:`Line.events` and the shift report.
EVENTS_KEPT = 2000


@dataclass(frozen=True)
class Count:
    """A PackML count record (``PackMLCountDataType``): ``count`` since the last Reset, ``acc_count``
    since the line was made."""

    id: int
    name: str
    unit: str
    count: int
    acc_count: int


@dataclass
class HandOff:
    """An object the cell gave up on, waiting for (or taken by) an operator."""

    id: int
    object_class: str | None
    position: list[float] | None  # world (x, y, z) m where the cell gave up, or None
    reason: str
    t: float  # clock s
    order: str | None
    confirmed: bool = False
    taken: str | None = None  # in simulation: the object the simulated operator took

    def as_dict(self) -> dict:
        return {"id": self.id, "class": self.object_class, "position": self.position, "reason": self.reason,
                "t": round(self.t, 3), "order": self.order, "confirmed": self.confirmed}


@dataclass(frozen=True)
class BinStatus:
    name: str
    count: int  # objects placed since it was last emptied
    capacity: int | None  # None: no limit

    @property
    def full(self) -> bool:
        return self.capacity is not None and self.count >= self.capacity


@dataclass(frozen=True)
class LineStatus:
    """A consistent snapshot of the line (:meth:`Line.status`); times in seconds of the cell's clock.

    Attributes:
        state, unit_mode: PackML's (TR88 numbers).
        mach_speed: the pick rate set (picks/min; 0: as fast as the cell can); ``cur_mach_speed``
            the rate of the latest placements (picks/min).
        blocked: an open line of the current order cannot go on because its bin is full.
        starved: nothing the current order needs (and can place) is in the workspace.
        processed, defective: per class, objects placed in a bin, objects handed off.
        stop_reason: (id, message) of the latest cause of a stop, hold, suspension or abort
            ((0, "") before any).
        warnings: what an operator should know now (full bins, pending hand-offs).
        time_since_reset: clock seconds since the latest Reset (or since the line was made).
        clock: the cell's clock now.
        orders: every order kept, as dicts (``Order.as_dict``).
        handoffs: the hand-offs not yet confirmed.
        bins: each bin's fill.
        picks: objects placed since the line was made.
    """

    state: State
    unit_mode: UnitMode
    mach_speed: float
    cur_mach_speed: float
    blocked: bool
    starved: bool
    processed: tuple[Count, ...]
    defective: tuple[Count, ...]
    stop_reason: tuple[int, str]
    warnings: tuple[str, ...]
    time_since_reset: float
    clock: float
    orders: tuple[dict, ...]
    handoffs: tuple[HandOff, ...]
    bins: tuple[BinStatus, ...]
    picks: int


#: Ids of the stop reasons (``StopReason.ID``).
STOP_REASONS = {"command": 1, "starved": 2, "blocked": 3, "handoff": 4, "tree": 5, "robot fault": 6,
                "homing failed": 7, "internal error": 8, "server stopped": 9}


@dataclass
class _Counters:
    since_reset: collections.Counter = field(default_factory=collections.Counter)
    total: collections.Counter = field(default_factory=collections.Counter)

    def add(self, cls: str) -> None:
        self.since_reset[cls] += 1
        self.total[cls] += 1

    def records(self, classes: Iterable[str], unit: str) -> tuple[Count, ...]:
        return tuple(Count(i + 1, cls, unit, self.since_reset[cls], self.total[cls]) for i, cls in enumerate(classes))


class Line:
    """One cell on a line: orders, PackML states, supply and bins (see the module docstring).

    Args:
        scenario: the scenario (file or loaded) of the cell; its ``supply:`` section, if any, gives
            the simulated totes and the bins' capacity.  Its ``tree`` is not used: a line runs
            :func:`~cell.line.tree.line_tree`.
        seed: the run's seed (default the scenario's): the cell's and the simulated totes'.
        backend, backend_settings: another registered backend (``backend.kind``) and settings changed
            key by key, as for :meth:`Cell.from_scenario <cell.cell.Cell.from_scenario>`; ``gui``: show
            the backend's window.
        count_compute: on a simulated clock, charge the wall time of perception and decisions
            to the simulated clock (:class:`skills.clocked_executor.ClockedExecutor`), so that simulated
            rates include them as a real cell's would.  Runs are then not deterministic.
        bin_capacity: objects a bin holds (default the scenario's ``supply.bin_capacity``; None: no limit).

    The line starts Stopped in Produce mode: Reset (the arm goes home), then Start.
    """

    def __init__(self, scenario: str | Path | Scenario, *, seed: int | None = None, backend: str | None = None,
                 backend_settings: Mapping | None = None, gui: bool = False, count_compute: bool = False,
                 bin_capacity: int | None = None) -> None:
        scenario = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
        if backend is not None or backend_settings is not None:
            scenario = scenario.with_overrides(backend=backend, backend_settings=backend_settings)
        if scenario.protocol == "paper-sim":
            raise UserError(f"{scenario.source}: a line picks and sorts; the paper-sim protocol (removing objects) "
                            "cannot run on it")
        # no operations budget, no time limit: a shift has neither (the line's tree has no budget guard)
        scenario = replace(scenario, limits=replace(scenario.limits, max_sim_seconds=86_400.0))
        self.scenario = scenario
        self.seed = scenario.seed if seed is None else int(seed)
        parts = build_backend(scenario, self.seed, gui)  # the registered backend's parts, before the cell: ...
        try:
            executor = None  # ... a clocked executor reads their clock
            if count_compute and getattr(parts.robot.clock, "simulated", False):
                executor = ClockedExecutor(parts.robot.clock, parts.robot.control_period)
            self.cell = Cell(scenario, self.seed, tree=line_tree(), parts=parts, executor=executor, gui=gui)
        except BaseException:
            parts.closer()
            raise
        self.cell.max_sim_seconds = math.inf
        self.executor = executor
        settings = scenario.supply
        self.supply: SimSupply | None = None
        if settings is not None and parts.sim is not None:  # a simulated world the conveyor can tip totes into
            self.supply = SimSupply(settings, parts.sim, scenario.layout(), np.random.default_rng([self.seed, 1]))
        self.classes: tuple[str, ...] = tuple(CLASS_COLOURS)
        layout = scenario.layout()
        self.book = OrderBook(self.classes, tuple(b.name for b in layout.bins))
        self.capacity: int | None = bin_capacity if bin_capacity is not None else (
            settings.bin_capacity if settings is not None else None)
        self._lock = threading.RLock()
        self._hooks: list[Callable[[dict], None]] = []
        self._events: collections.deque[dict] = collections.deque(maxlen=EVENTS_KEPT)
        self._actions: list[Callable[[], None]] = []  # host requests the ticking thread carries out
        self.state = State.STOPPED
        self.unit_mode = UnitMode.PRODUCE
        self.mach_speed = 0.0
        self._entered: State | None = None
        self._order: Order | None = None  # the order the cell works on (Running)
        self._wanted: dict[str, str] = {}  # class -> bin the cell's goal is set to
        self._starved_for: frozenset[str] | None = None  # the wanted classes when the tree found none of them
        self._suspended_by_command = False
        self._hold_cause: tuple[str, str] | None = None  # (stop-reason kind, message) of a cause seen in a tick
        self._closing = False
        self._final_speed = 0.0
        self._placed_now = False  # a placement in the latest tick (the arm is over a bin)
        self._pass_started_at: float | None = None  # clock s the latest pass was let start (MachSpeed)
        self._pacing = False  # the cell is paused between passes to keep MachSpeed
        self._handed_off_since_hold = False  # Unhold then clears the tree's memory of recent operations
        self._home: Step | None = None
        self._bin_fill = {b.name: 0 for b in layout.bins}
        self._processed, self._defective = _Counters(), _Counters()
        self._handoffs: list[HandOff] = []
        self._handoff_ids = 0
        self._pick_times: collections.deque[float] = collections.deque(maxlen=RATE_WINDOW)
        self._picks = 0
        self._stop_reason: tuple[int, str] = (0, "")
        self._reset_at = 0.0
        self._now = self.cell.robot.clock.now()
        self._state_seconds: collections.Counter = collections.Counter()  # state -> clock s spent in it
        self._state_since = self._now
        self._orders_ended: collections.Counter = collections.Counter()  # end state -> orders
        self._thread: threading.Thread | None = None
        self._stop_thread = threading.Event()
        self.failure: BaseException | None = None
        self.cell.on_event(self._on_cell_event)
        self.cell.pause()  # Stopped: no pass runs until Start

    # -- what a host reads -------------------------------------------------------------------------------
    def on_event(self, hook: Callable[[dict], None]) -> None:
        """Call ``hook(event)`` for every line event from now on (``state``, ``order_started``,
        ``order_ended``, ``handoff``, ``bin_full``, ``bin_emptied``, ``tote``, ``refused``...), on the
        ticking thread or the commanding thread; it must return quickly."""
        with self._lock:
            self._hooks.append(hook)

    def events(self) -> list[dict]:
        """The latest line events (at most :data:`EVENTS_KEPT`)."""
        with self._lock:
            return list(self._events)

    def state_seconds(self) -> dict[str, float]:
        """Clock seconds spent in each state since the line was made (the current one up to now)."""
        with self._lock:
            spent = collections.Counter(self._state_seconds)
            spent[self.state] += self._now - self._state_since
            return {state.label: round(seconds, 3) for state, seconds in spent.items() if seconds > 0}

    def order(self, order_id: str) -> Order:
        with self._lock:
            return self.book.get(order_id)

    def status(self) -> LineStatus:
        """A snapshot of the line for any thread (see :class:`LineStatus`)."""
        with self._lock:
            pending = tuple(replace(h) for h in self._handoffs if not h.confirmed)
            bins = tuple(BinStatus(name, n, self.capacity) for name, n in self._bin_fill.items())
            warnings = [f"bin {b.name} is full ({b.count}/{b.capacity}): empty it" for b in bins if b.full]
            warnings += [f"hand-off {h.id}: take the {h.object_class or 'object'} at {h.position} ({h.reason}) and "
                         "confirm" for h in pending]
            return LineStatus(
                state=self.state, unit_mode=self.unit_mode, mach_speed=self.mach_speed,
                cur_mach_speed=self._rate(), blocked=self._blocked(), starved=self._starved_for is not None,
                processed=self._processed.records(self.classes, "objects"),
                defective=self._defective.records(self.classes, "objects"), stop_reason=self._stop_reason,
                warnings=tuple(warnings), time_since_reset=self._now - self._reset_at, clock=self._now,
                orders=tuple(o.as_dict() for o in self.book.orders), handoffs=pending, bins=bins, picks=self._picks)

    # -- PackML commands ------------------------------------------------------------------------------------
    def command(self, command: Command | str | int) -> State:
        """Apply a PackML command (a :class:`Command`, its name or TR88 number); returns the state it
        leads to.  LineError (``BadInvalidState``) where the state table or the unit mode refuses it,
        or where the line has a reason (Unhold with an object waiting for the operator)."""
        command = _command(command)
        with self._lock:
            why = refusal(self.state, command, self.unit_mode)
            if why is None and command is Command.UNHOLD and any(not h.confirmed for h in self._handoffs):
                pending = next(h for h in self._handoffs if not h.confirmed)
                why = (f"Unhold: hand-off {pending.id} ({pending.object_class or 'an object'}: {pending.reason}) "
                       "waits for the operator; confirm it first")
            if why is not None:
                self._emit("refused", command=command.label, reason=why)
                raise LineError(why, "BadInvalidState")
            new = target(self.state, command)
            if command in (Command.STOP, Command.HOLD, Command.SUSPEND, Command.ABORT):
                self._stop_reason = (STOP_REASONS["command"], f"{command.label} command")
            self._suspended_by_command = command is Command.SUSPEND or (
                self._suspended_by_command and command is not Command.UNSUSPEND)
            self._go(new, f"{command.label} command")
            return new

    def reset(self) -> State:
        return self.command(Command.RESET)

    def start(self) -> State:
        return self.command(Command.START)

    def stop(self) -> State:
        return self.command(Command.STOP)

    def hold(self) -> State:
        return self.command(Command.HOLD)

    def unhold(self) -> State:
        return self.command(Command.UNHOLD)

    def suspend(self) -> State:
        return self.command(Command.SUSPEND)

    def unsuspend(self) -> State:
        return self.command(Command.UNSUSPEND)

    def abort(self) -> State:
        return self.command(Command.ABORT)

    def clear(self) -> State:
        return self.command(Command.CLEAR)

    def set_unit_mode(self, mode: UnitMode | str | int) -> None:
        """Change the unit mode (Produce, Maintenance, Manual); LineError ``BadInvalidState`` unless the
        cell stands still (Stopped, Idle, Aborted, Complete), ``BadInvalidArgument`` for an unknown mode."""
        mode = _enum(UnitMode, mode, "unit mode")
        with self._lock:
            if self.state not in MODE_CHANGE_STATES:
                raise LineError(f"the unit mode changes only in {', '.join(s.label for s in MODE_CHANGE_STATES)}, "
                                f"not in {self.state.label}", "BadInvalidState")
            self.unit_mode = mode
            self._emit("unit_mode", mode=mode.label)

    def set_speed(self, picks_per_minute: float) -> None:
        """Set the speed (``MachSpeed``), operations per minute: no pass (one lift or push) starts
        sooner than 60 / speed s after the one before started; 0: as fast as the cell can.  LineError
        ``BadInvalidArgument`` below 0."""
        if not isinstance(picks_per_minute, int | float) or not picks_per_minute >= 0:
            raise LineError(f"the speed must be a number of picks per minute >= 0, not {picks_per_minute!r}")
        with self._lock:
            self.mach_speed = float(picks_per_minute)

    # -- orders ---------------------------------------------------------------------------------------------
    def store(self, order: Order | str, lines: Iterable[OrderLine | tuple] | None = None) -> Order:
        """Store an order (an :class:`Order`, or an id and its lines) after the others.  LineError
        ``BadInvalidArgument`` for an unknown class, a count below 1, a bin that does not exist, a
        duplicate id, no lines; nothing is stored then."""
        order = _order(order, lines)
        with self._lock:
            self.book.store(order)
            self._emit("order_stored", order=order.id, lines=[r.as_dict() for r in order.results])
            return order

    def store_and_start(self, order: Order | str, lines: Iterable[OrderLine | tuple] | None = None) -> Order:
        """Store an order and start it: in Idle the Start command follows; in Execute (and the states
        that return to it by themselves) it runs when its turn comes.  LineError ``BadInvalidState``
        elsewhere, as for a bad order: nothing is stored then."""
        order = _order(order, lines)
        with self._lock:
            if self.state is State.IDLE:
                why = refusal(self.state, Command.START, self.unit_mode)
            elif self.state in (State.STARTING, State.EXECUTE, State.SUSPENDING, State.SUSPENDED,
                                State.UNSUSPENDING, State.UNHOLDING):
                why = None
            else:
                why = f"StoreAndStart: the cell is {self.state.label}; an order starts from Idle or while it executes"
            if why is not None:
                self.book.check(order)  # a bad order is refused as such first
                raise LineError(why, "BadInvalidState")
            self.store(order)
            if self.state is State.IDLE:
                self.command(Command.START)
            return order

    def cancel(self, order_id: str) -> Order:
        """Cancel an order: a stored one ends Cancelled; the running one ends Failed ("cancelled", with
        its lines' results) and the cell goes on with the next at the end of the operation under way.
        LineError ``BadNotFound`` for an unknown id, ``BadInvalidState`` for an ended order."""
        with self._lock:
            order = self.book.get(order_id)
            if order.state.ended:
                raise LineError(f"order {order_id!r} has ended already ({order.state.value})", "BadInvalidState")
            self._end_order(order, OrderState.FAILED if order.state is OrderState.RUNNING else OrderState.CANCELLED,
                            "cancelled")
            return order

    # -- what the floor tells the cell ------------------------------------------------------------------------
    def empty_bin(self, name: str) -> None:
        """The operator emptied bin ``name`` (took its tote away): it counts as empty again and the cell
        unblocks; in simulation its objects leave the world.  Any state.  LineError ``BadInvalidArgument``
        for an unknown bin."""
        with self._lock:
            if name not in self._bin_fill:
                raise LineError(f"no bin {name!r} (the cell has {', '.join(self._bin_fill)})")
            self._actions.append(lambda: self._do_empty_bin(name))

    def confirm_handoff(self, handoff_id: int = 0) -> None:
        """The operator took the handed-off object ``handoff_id`` (0: every pending one); in simulation
        the simulated operator takes it out of the world.  Unhold is allowed once none is pending.
        Any state.  LineError ``BadNotFound`` when there is no such pending hand-off."""
        with self._lock:
            pending = [h for h in self._handoffs if not h.confirmed and handoff_id in (0, h.id)]
            if not pending:
                raise LineError("no hand-off is pending" if handoff_id == 0 else
                                f"no pending hand-off {handoff_id}", "BadNotFound")
            for h in pending:
                h.confirmed = True
                self._emit("handoff_confirmed", id=h.id)
            self._actions.append(lambda: self._do_take(pending))

    def material_arrived(self) -> None:
        """New material is in the workspace (a conveyor's signal on a real cell): a cell starved of it
        looks again.  Any state."""
        with self._lock:
            self._starved_for = None

    # -- running ---------------------------------------------------------------------------------------------------
    def step(self) -> None:
        """One cycle on the ticking thread: carry out the hosts' requests, enter the new state and make
        the decisions due between passes, tick the cell once (one control period), then the
        decisions that follow it."""
        with self._lock:
            actions, self._actions = self._actions, []
        for action in actions:
            action()
        self._before_tick()
        self.cell.tick()
        self._now = self.cell.robot.clock.now()
        self._after_tick()

    def run_until(self, done: Callable[[Line], bool], max_seconds: float = 600.0) -> bool:
        """Step until ``done(line)`` or ``max_seconds`` of the cell's clock passed; True if done."""
        deadline = self._now + max_seconds
        while not done(self):
            if self._now >= deadline:
                return False
            self.step()
        return True

    def run_in_thread(self, realtime: bool = True) -> threading.Thread:
        """Tick on a thread of its own until :meth:`close`: at the wall clock's pace (``realtime``; a
        simulated cell then runs no faster than a real one) or as fast as it computes.  An exception
        there aborts the line: the cell is stopped safely, ``failure`` holds it, the thread ends."""
        if self._thread is not None:
            raise RuntimeError("the line ticks on a thread already")
        self._thread = threading.Thread(target=self._loop, args=(realtime,), name="pickcell-line", daemon=True)
        self._thread.start()
        return self._thread

    def _loop(self, realtime: bool) -> None:
        wall0, clock0 = time.perf_counter(), self._now
        try:
            while not self._stop_thread.is_set():
                self.step()
                if realtime:
                    ahead = (self._now - clock0) - (time.perf_counter() - wall0)
                    if ahead > 0:
                        time.sleep(ahead)
                    elif ahead < -1.0:  # more than a second behind (heavy compute): do not race to catch up
                        wall0, clock0 = time.perf_counter(), self._now
        except BaseException as exc:  # noqa: BLE001 - the cell must end stopped whatever went wrong
            self.failure = exc
            with self._lock:
                self._stop_reason = (STOP_REASONS["internal error"], f"{type(exc).__name__}: {exc}")
                self._go(State.ABORTED, "internal error")
            try:
                self.cell.stop(f"internal error: {exc}")
                self.cell.tick()
            except BaseException:  # noqa: BLE001
                pass

    def halt(self, reason: str = "the line was shut down") -> float:
        """Stop ticking and stop the cell safely (the tree halts, the arm brakes and settles, the hand
        holds what it holds); :meth:`report` still works.  Returns the arm's largest joint speed at the
        end, rad/s.  Idempotent."""
        self._stop_thread.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=30.0)
        if self._closing:
            return self._final_speed
        self._closing = True
        self.cell.stop(reason)
        self.cell.tick()  # the stop is served: the tree halts, the arm brakes and settles
        self._final_speed = float(np.abs(self.cell.robot.arm.joint_velocities()).max())
        return self._final_speed

    def close(self, reason: str = "the line was shut down") -> float:
        """:meth:`halt`, then close the cell and its backend; returns the arm's last joint speed, rad/s."""
        speed = self.halt(reason)
        self.cell.close()
        return speed

    def report(self) -> dict:
        """The shift so far: the cell's report (its ``objects`` judged where there is an oracle), the
        line's status, its events, and where every object that left the world went (``fates``)."""
        status = self.status()
        report = self.cell.report()
        report.pop("events", None)
        report.update({
            "line": {"state": status.state.label, "unit_mode": status.unit_mode.label, "picks": status.picks,
                     "orders": list(status.orders), "orders_ended": dict(self._orders_ended),
                     "handoffs": [h.as_dict() for h in self._handoffs],
                     "bins": [{"name": b.name, "count": b.count, "capacity": b.capacity} for b in status.bins],
                     "processed": {c.name: c.acc_count for c in status.processed},
                     "defective": {c.name: c.acc_count for c in status.defective},
                     "compute_seconds": round(self.executor.charged, 3) if self.executor is not None else None,
                     "totes": self.supply.totes if self.supply is not None else None,
                     "events": self.events()},
            "fates": dict(self.supply.fates) if self.supply is not None else {},
            "state_seconds": self.state_seconds(),
        })
        return report

    # -- the state machine, on the ticking thread ------------------------------------------------------------
    def _go(self, new: State, cause: str) -> None:
        """Enter ``new`` (under the lock); the ticking thread runs its entry at its next step."""
        old, self.state = self.state, new
        if old is not new:
            self._state_seconds[old] += self._now - self._state_since
            self._state_since = self._now
            self._emit("state", state=new.label, number=int(new), previous=old.label, cause=cause)

    def _complete(self, expected: State, new: State, cause: str) -> bool:
        """``expected`` -> ``new`` unless a command moved the state meanwhile."""
        with self._lock:
            if self.state is not expected:
                return False
            self._go(new, cause)
            return True

    def _before_tick(self) -> None:
        for _ in range(4):  # a few states may follow one another before time moves on
            with self._lock:
                state = self.state
            if state is not self._entered:
                self._entered = state
                self._enter(state)
            if not self._decide(state):
                return

    def _enter(self, state: State) -> None:
        cell = self.cell
        if state is State.RESETTING:
            self._cancel_home()
            self._hold_cause = None  # a cause seen on the way down is over (a pending hand-off stays listed)
            if cell.done:
                cell.go_on()
            cell.pause()
            with self._lock:
                self._processed.since_reset.clear()
                self._defective.since_reset.clear()
                self._reset_at = self._now
            self._home = cell.services.motions.to_joints("home", np.asarray(self.scenario.layout().home_joints))
            self._home.use_executor(cell.services.executor)
            self._home.start()
        elif state is State.STARTING:
            with self._lock:
                self._take_next_order()
            if cell.done:
                cell.go_on()
            self._set_goal()
            cell.resume()
        elif state is State.HOLDING:
            cell.pause()
        elif state is State.UNHOLDING:
            if cell.done:
                cell.go_on()
            if self._handed_off_since_hold:  # the operator took what the cell gave up on: a fresh look
                cell.forget_decisions()
                self._handed_off_since_hold = False
            cell.resume()
        elif state is State.UNSUSPENDING:
            with self._lock:
                self._starved_for = None
            cell.resume()
        elif state is State.STOPPING:
            self._cancel_home()
            if cell.paused and cell.pass_running:
                cell.resume()  # the held operation runs to its end
        elif state is State.ABORTING:
            self._cancel_home()
            cell.interrupt()
            with self._lock:
                if self._order is not None:
                    self._end_order(self._order, OrderState.FAILED, "aborted")

    def _decide(self, state: State) -> bool:
        """The transitions due before this tick; True when the state changed."""
        cell = self.cell
        if state is State.STARTING:
            return self._complete(state, State.EXECUTE, "state complete")
        if state is State.EXECUTE and not cell.pass_running:
            return self._between_passes()
        if state in (State.STOPPING, State.SUSPENDING, State.COMPLETING) and not cell.pass_running:
            cell.pause()  # served at the start of this tick: no new pass
            return False
        if state is State.SUSPENDED and not self._suspended_by_command:
            with self._lock:
                clear = self._order is None or (self._starved_for is None and not (
                    self._wanted_now() == {} and self._open_lines()))
            if clear:
                return self._complete(state, State.UNSUSPENDING, "the external cause cleared")
        if state is State.CLEARING:
            health = cell.parts.health
            if health is not None and health():
                return False  # the fault is still there: Clearing waits (Abort is still allowed)
            hand, why = cell.robot.hand, "in the hand when the cell was aborted"
            if self.supply is not None:  # the simulated operator takes it out of the cup
                taken = self.supply.take_from_hand()
                if taken is not None:
                    self._record_handoff(None, None, why, taken=taken)
            elif hand.vacuum_sealed() or hand.holding():  # a real operator: reported, to be confirmed
                self._record_handoff(None, None, why)
                self._hold_cause = None  # nothing to hold: the cell is stopped
            leave_hand_safe(hand)
            return self._complete(state, State.STOPPED, "state complete")
        return False

    def _between_passes(self) -> bool:
        """Execute, no pass under way: move on in the orders, find the cause to suspend, set the goal."""
        with self._lock:
            if self._order is not None and not self._order.open_lines():
                self._end_order(self._order, OrderState.COMPLETED)
            if self._order is None or self._order.state.ended:
                self._take_next_order()
            if self._order is None:
                self._go(State.COMPLETING, "no order left")
                return True
            wanted = self._wanted_now()
            if self._starved_for is not None and not set(wanted) <= self._starved_for:
                self._starved_for = None  # the order now needs something the tree has not looked for
            if self._starved_for is not None:
                self._stop_reason = (STOP_REASONS["starved"],
                                     f"starved: no {'/'.join(sorted(self._starved_for)) or 'object'} in the workspace")
                self._go(State.SUSPENDING, "starved")
                return True
            if not wanted:
                self._stop_reason = (STOP_REASONS["blocked"], "blocked: every bin the order needs is full")
                self._go(State.SUSPENDING, "blocked")
                return True
        self._set_goal()
        self._pace()
        return False

    def _pace(self) -> None:
        """With a speed set (``MachSpeed``), hold the cell between passes until 60 / speed s after the
        previous pass started; a pass is one operation (a lift or a push).  In simulation, hold it too
        while a tote tipped in at the last placement settles (``SimSupply.settling``)."""
        with self._lock:
            speed = self.mach_speed
        early = speed > 0 and self._pass_started_at is not None and self._now < self._pass_started_at + 60.0 / speed
        if early or (self.supply is not None and self.supply.settling(self._now)):
            if not self.cell.paused:
                self.cell.pause()
                self._pacing = True
            return
        if self._pacing:
            self.cell.resume()
            self._pacing = False
        self._pass_started_at = self._now

    def _after_tick(self) -> None:
        cell = self.cell
        placed_now, self._placed_now = self._placed_now, False
        with self._lock:
            state = self.state
        if self.supply is not None:
            if self._starved_for is not None and state in (State.SUSPENDING, State.SUSPENDED):
                if self.supply.request(self._now, self._needs()):
                    self._emit("tote_requested")
            if placed_now and self.supply.after_placement(self._now, self._needs()):
                self._emit("tote", number=self.supply.totes, why="low")
            if self.supply.poll(self._now):
                with self._lock:
                    self._starved_for = None
                    self._emit("tote", number=self.supply.totes, why="starved")
        if state is State.EXECUTE and cell.done and not self._closing and self._hold_cause is None:
            self._cell_ended(cell.record.stop_reason or "its run ended")
            return
        if self._hold_cause is not None and state is State.EXECUTE:  # else it waits until Execute
            kind, message = self._hold_cause
            self._hold_cause = None
            with self._lock:
                self._stop_reason = (STOP_REASONS[kind], message)
                self._go(State.HOLDING, "internal cause")
            return
        if state is State.HOLDING and self._cell_held():
            self._complete(state, State.HELD, "state complete")
        elif state in (State.UNHOLDING, State.UNSUSPENDING) and not cell.paused:
            self._complete(state, State.EXECUTE, "state complete")
        elif state in (State.STOPPING, State.SUSPENDING, State.COMPLETING) and self._cell_held() \
                and not cell.pass_running:
            done = {State.STOPPING: State.STOPPED, State.SUSPENDING: State.SUSPENDED, State.COMPLETING: State.COMPLETE}
            with self._lock:
                if state is State.STOPPING and self._order is not None:
                    self._end_order(self._order, OrderState.FAILED, "stopped")
            self._complete(state, done[state], "state complete")
        elif state is State.ABORTING and cell.paused and self._arm_still():
            self._complete(state, State.ABORTED, "state complete")
        elif state is State.RESETTING and self._home is not None:
            result = self._home.poll()
            if result.status is StepStatus.SUCCESS:
                self._home = None
                self._complete(state, State.IDLE, "state complete")
            elif result.status is StepStatus.FAILURE:
                self._home = None
                with self._lock:
                    self._stop_reason = (STOP_REASONS["homing failed"], f"homing failed: {result.message}")
                    self._go(State.ABORTING, "homing failed")

    # -- the cell's events (ticking thread, inside cell.tick) ---------------------------------------------------
    def _on_cell_event(self, event: dict) -> None:
        kind = event["event"]
        if kind == "placed":
            self._placed(event["object_class"], event["bin"], event["t"])
        elif kind == "workspace_empty":
            with self._lock:
                self._starved_for = frozenset(self._wanted)
        elif kind == "handoff":
            self._record_handoff(event.get("object_class"), event.get("position"), event["reason"])

    def _placed(self, cls: str | None, bin_name: str, t: float) -> None:
        self._placed_now = True
        with self._lock:
            self._picks += 1
            self._pick_times.append(t)
            if cls is not None:
                self._processed.add(cls)
            self._bin_fill[bin_name] = self._bin_fill.get(bin_name, 0) + 1
            if self.capacity is not None and self._bin_fill[bin_name] == self.capacity:
                self._emit("bin_full", bin=bin_name, count=self.capacity)
            order = self._order
            line = order.line_for(cls, bin_name) if order is not None and not order.state.ended else None
            if line is not None:
                line.picked += 1
                if not order.open_lines():
                    self._end_order(order, OrderState.COMPLETED)
            else:
                self._emit("unordered_pick", object_class=cls, bin=bin_name,
                           order=order.id if order is not None else None)

    def _cell_ended(self, reason: str) -> None:
        """The cell's run ended in Execute (a guard's stop, failed passes, a robot fault): a fault aborts
        the line; anything else is an object the cell gave up on, handed off (the cell is Held until the
        operator confirms, and Unhold lets it go on)."""
        health = self.cell.parts.health
        if health is not None and health():
            with self._lock:
                self._stop_reason = (STOP_REASONS["robot fault"], reason)
                self._go(State.ABORTING, "robot fault")
            return
        last = next((e for e in reversed(self.cell.record.events) if e["event"] in ("lift_attempt", "push")), {})
        self._record_handoff(None, last.get("position") or last.get("start"), f"the cell gave up: {reason}")

    def _record_handoff(self, cls: str | None, position, reason: str, taken: str | None = None) -> None:
        with self._lock:
            self._handoff_ids += 1
            order = self._order if self._order is not None and not self._order.state.ended else None
            handoff = HandOff(self._handoff_ids, cls, None if position is None else [float(v) for v in position],
                              reason, self._now, order.id if order is not None else None,
                              confirmed=taken is not None, taken=taken)
            self._handoffs.append(handoff)
            if cls is not None:
                self._defective.add(cls)
            if order is not None:
                line = order.line_for(cls)
                if line is not None:
                    line.handed_off += 1
            self._emit("handoff", **handoff.as_dict())
            if taken is None:
                self._hold_cause = ("handoff", f"hand-off {handoff.id}: {reason}")
                self._handed_off_since_hold = True

    # -- helpers (under the lock unless said) ---------------------------------------------------------------------
    def _emit(self, event: str, **data) -> None:
        entry = {"t": round(self._now, 3), "event": event, **data}
        self._events.append(entry)
        for hook in self._hooks:
            hook(entry)

    def _take_next_order(self) -> None:
        order = self.book.current()
        self._order = order
        if order is not None and order.state is OrderState.STORED:
            order.state = OrderState.RUNNING
            self._emit("order_started", order=order.id)

    def _end_order(self, order: Order, state: OrderState, reason: str = "") -> None:
        self.book.end(order, state, reason)
        self._orders_ended[state.value] += 1
        if order is self._order:
            self._order = None
        self._emit("order_ended", order=order.id, state=state.value, reason=reason,
                   lines=[r.as_dict() for r in order.results])

    def _needs(self) -> dict[str, int]:
        """Class -> objects the orders not ended still need (what a warehouse would send)."""
        with self._lock:
            needs: collections.Counter = collections.Counter()
            for order in self.book.orders:
                if not order.state.ended:
                    for result in order.open_lines():
                        needs[result.line.cls] += result.short
            return dict(needs)

    def _open_lines(self) -> bool:
        return self._order is not None and bool(self._order.open_lines())

    def _wanted_now(self) -> dict[str, str]:
        """Class -> bin of the current order's first open line of each class whose bin has room."""
        wanted: dict[str, str] = {}
        if self._order is None:
            return wanted
        for result in self._order.open_lines():
            cls, name = result.line.cls, result.line.bin
            if cls not in wanted and not self._full(name):
                wanted[cls] = name
        return wanted

    def _blocked(self) -> bool:
        if self._order is None:
            return False
        wanted = self._wanted_now()
        return any(self._full(r.line.bin) and r.line.cls not in wanted for r in self._order.open_lines())

    def _full(self, name: str) -> bool:
        return self.capacity is not None and self._bin_fill[name] >= self.capacity

    def _rate(self) -> float:
        times = self._pick_times
        if self.state is not State.EXECUTE or len(times) < 2 or self._now - times[-1] > RATE_STALE_S:
            return 0.0
        return 60.0 * (len(times) - 1) / max(times[-1] - times[0], 1e-6)

    def _set_goal(self) -> None:
        """Point the cell's goal and sort rule at what the current order still needs (ticking thread)."""
        with self._lock:
            wanted = self._wanted_now()
        if wanted and wanted != self._wanted:
            self._wanted = wanted
            self.cell.set_goal(Goal(classes=tuple(sorted(wanted))), {**self.scenario.sort, **wanted})

    def _cell_held(self) -> bool:
        """The tree is not ticked: paused, or its run ended (a guard's stop) until ``go_on``."""
        return self.cell.paused or self.cell.done

    def _arm_still(self) -> bool:
        return float(np.abs(self.cell.robot.arm.joint_velocities()).max()) <= STILL_SPEED

    def _cancel_home(self) -> None:
        if self._home is not None:
            self._home.cancel()
            self._home = None

    def _do_empty_bin(self, name: str) -> None:
        taken = self.cell.empty_bin(name)
        if self.supply is not None:
            for obj in taken:
                self.supply.fates[obj] = f"shipped in bin {name}"
        with self._lock:
            count, self._bin_fill[name] = self._bin_fill[name], 0
            self._emit("bin_emptied", bin=name, count=count, objects=len(taken))

    def _do_take(self, handoffs: list[HandOff]) -> None:
        if self.supply is None:
            return
        for h in handoffs:
            h.taken = self.supply.take_handoff(h.position, h.object_class)


def _command(value: Command | str | int) -> Command:
    return _enum(Command, value, "command")


def _enum(kind, value, what: str):
    try:
        if isinstance(value, kind):
            return value
        if isinstance(value, str):
            return kind[value.strip().upper()]
        return kind(int(value))
    except (KeyError, ValueError, TypeError):
        names = ", ".join(m.label for m in kind)
        raise LineError(f"unknown {what} {value!r} ({names})") from None


def _order(order: Order | str, lines) -> Order:
    if isinstance(order, Order):
        return order
    if lines is None:
        raise LineError(f"order {order!r} has no lines")
    return Order.of(order, lines)
