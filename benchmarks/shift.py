"""A simulated shift on a line: orders arriving, totes refilled, bins emptied, items handed off.

Run from the repository root: ``python benchmarks/shift.py [--picks N] [SCENARIO]`` (default 1000
picks of ``scenarios/line/toy_blocks.yaml``).  It starts ``pickcell serve SCENARIO --speed max`` on
127.0.0.4 and plays the rest of the plant through the real asyncua client:

- the MES keeps two orders stored (1 or 2 lines of 1 to 3 objects of a random class to tote A or
  B), starting the first with ``StoreAndStart``;
- the tote operator empties a full bin (``EmptyBin``) ``--bin-swap`` s of the cell's clock after it
  filled; the floor operator takes an item the cell handed off (``ConfirmHandOff``, ``Unhold``)
  ``--operator`` s after the cell asked; the simulated conveyor brings a tote of 8 blocks 4 s
  after the cell is starved (the scenario's ``supply``);
- a probe calls a method (``Cancel`` of an order that does not exist: a full round trip through
  the adapter and the Line, refused, changing nothing) every 0.2 s and reads the status at 10 Hz,
  timing every call.

**Time.**  ``picks_per_hour`` is picks per hour of the cell's simulated clock, everything
included: motions, pushes, failed lifts, tote exchanges, the cell waiting for an operator, and the
compute of perception and decisions.  The compute is counted by running the cell on
:class:`skills.clocked_executor.ClockedExecutor` (``pickcell serve`` without ``--free-compute``): each
job's measured wall time is charged to the simulated clock as if the arm had waited for it, the
jobs one after another, as on a real cell whose worker thread computes while the arm holds
still.  ``motion_only_picks_per_hour`` is the bound without compute and waiting: picks per hour of
the time the cell spent in Execute less the charged compute (its motions: lifts, carries, pushes,
failed lifts, going back to look).

The last line is one JSON object: ``picks``, ``picks_per_hour``, ``motion_only_picks_per_hour``,
``sim_seconds``, ``compute_seconds``, ``waiting_seconds`` (by state), ``orders_completed``,
``orders_failed``, ``handoffs``, ``totes``, ``bins_emptied``, ``pushes``, ``lift_attempts``,
``failed_lifts``, ``objects_total``, ``objects`` (how many ended where), ``objects_lost`` (each
with why), ``objects_unaccounted`` (objects with no known end: 0 is right), ``rss_mb_at_100``,
``rss_growth_mb`` (the server's resident memory after the first 100 picks to the end),
``method_roundtrip_p50_ms`` / ``_p99_ms`` / ``_max_ms``, ``read_roundtrip_p99_ms``, ``wall_seconds``.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np
from asyncua import Client, ua

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_SCENARIO = ROOT / "scenarios" / "line" / "toy_blocks.yaml"
NS = "urn:pickcell:line"
CLASSES = ("red", "green", "blue", "yellow")
#: A shift with no pick for this long (s of the cell's clock) is stuck: the benchmark fails.
STALL_S = 600.0


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


class Plant:
    """The MES, the operators and the probe, as one asyncua client of the served cell."""

    def __init__(self, client: Client, idx: int, args, rng: np.random.Generator, server_pid: int) -> None:
        self.client, self.idx, self.args, self.rng, self.pid = client, idx, args, rng, server_pid
        self.method_ms: list[float] = []
        self.read_ms: list[float] = []
        self.orders = 0
        self.rss_at_100: float | None = None
        self.full_since: dict[str, float] = {}
        self.held_since: float | None = None
        self.bins_emptied = 0
        self.last_done, self.last_progress = 0, 0.0

    def node(self, name: str):
        return self.client.get_node(ua.NodeId(f"PickCell.{name}", self.idx))

    async def call(self, name: str, *args) -> str:
        """Call ``name`` (``JobOrderControl.Store``...), timed; the status name."""
        parent = ".".join(["PickCell", *name.split(".")[:-1]])
        start = time.perf_counter()
        try:
            await self.client.get_node(ua.NodeId(parent, self.idx)).call_method(self.node(name), *args)
            status = "Good"
        except ua.UaStatusCodeError as error:
            status = type(error).__name__
        self.method_ms.append((time.perf_counter() - start) * 1000)
        return status

    async def read(self, *names: str) -> list:
        start = time.perf_counter()
        values = await self.client.read_values([self.node(n) for n in names])
        self.read_ms.append((time.perf_counter() - start) * 1000)
        return values

    def new_order(self) -> tuple[str, list]:
        self.orders += 1
        count = int(self.rng.integers(1, 3))
        classes = self.rng.choice(CLASSES, size=count, replace=False)
        lines = [ua.PickOrderLine(Class=str(c), Count=int(self.rng.integers(1, 4)),
                                  Bin=str(self.rng.choice(["A", "B"]))) for c in classes]
        return f"shift-{self.orders}", lines

    async def probe(self, stop: asyncio.Event) -> None:
        while not stop.is_set():
            await self.call("JobOrderControl.Cancel", "no-such-order")
            await asyncio.sleep(0.2)

    async def run(self, picks: int) -> float:
        """Run the shift until ``picks`` objects were placed; the cell's clock at its start."""
        await self.call("Reset")
        while (await self.read("Status.StateCurrent"))[0] != 4:
            await asyncio.sleep(0.05)
        start_clock = (await self.read("CellClock"))[0]
        self.last_progress = start_clock
        await self.call("JobOrderControl.StoreAndStart", *self.new_order())
        stop = asyncio.Event()
        probe = asyncio.create_task(self.probe(stop))
        try:
            while True:
                state, clock, processed, jobs, bins, handoffs = await self.read(
                    "Status.StateCurrent", "CellClock", "Admin.ProdProcessedCount", "JobOrderControl.JobOrderList",
                    "Bins", "HandOffs")
                done = sum(c.AccCount for c in processed)
                if done > self.last_done:
                    self.last_done, self.last_progress = done, clock
                elif clock - self.last_progress > STALL_S:
                    raise RuntimeError(f"no pick for {STALL_S:.0f} s of the cell's clock (state {state}) after {done}")
                if self.rss_at_100 is None and done >= 100:
                    self.rss_at_100 = rss_mb(self.pid)
                if done >= picks:
                    return start_clock
                waiting = sum(o.State in ("Stored", "Running") for o in jobs)
                if state == 17:  # Complete: the orders ran out before the MES sent more
                    await self.call("Reset")
                elif state == 4:
                    await self.call("JobOrderControl.StoreAndStart", *self.new_order())
                elif waiting < 2 and state in (5, 6, 11, 13, 14):
                    await self.call("JobOrderControl.Store", *self.new_order())
                await self.attend(state, clock, bins, handoffs)
                await asyncio.sleep(0.1)
        finally:
            stop.set()
            await probe

    async def attend(self, state: int, clock: float, bins, handoffs) -> None:
        """The operators: swap a full tote after --bin-swap s, take a handed-off item after --operator s."""
        for b in bins:
            if b.Full:
                since = self.full_since.setdefault(b.Name, clock)
                if clock - since >= self.args.bin_swap and await self.call("EmptyBin", b.Name) == "Good":
                    self.bins_emptied += 1
                    del self.full_since[b.Name]
        if state == 11 and handoffs:
            self.held_since = clock if self.held_since is None else self.held_since
            if clock - self.held_since >= self.args.operator:
                await self.call("ConfirmHandOff", ua.Variant(0, ua.VariantType.UInt32))
                await self.call("Unhold")
                self.held_since = None
        elif state != 11:
            self.held_since = None


def accounting(report: dict) -> dict:
    """Where every object ended: counts, the lost ones with why, and the unaccounted."""
    fates = report["fates"]
    where, lost, unaccounted = Counter(), [], []
    for name, obj in report["objects"].items():
        location = obj["location"]
        if location.startswith("bin:"):
            where["in a bin"] += 1
        elif location == "workspace":
            where["on the table (workspace)"] += 1
        elif location == "held":
            where["in the hand"] += 1
        elif location in ("table", "fallen"):
            where["lost"] += 1
            why = "fell off the table" if location == "fallen" else "on the table outside the workspace"
            lost.append({"object": name, "class": obj["class"], "why": why, "position": obj["position"]})
        elif location == "removed" and name in fates:
            where[next(kind for kind in FATES if fates[name].startswith(kind))] += 1
        else:
            unaccounted.append(name)
    return {"objects": dict(where), "objects_lost": lost, "objects_unaccounted": len(unaccounted),
            "unaccounted_names": unaccounted[:20]}


#: What became of the objects that left the world (``cell.line.supply``'s fates), by their first words.
FATES = ("shipped", "handed off", "returned")
#: The states in which the cell waits (for material, a bin, an operator, an order).
WAITING = ("Suspended", "Held", "Idle", "Complete", "Stopped")


async def shift(args, url: str, pid: int) -> tuple[Plant, float]:
    async with Client(url, timeout=30) as client:
        await client.load_data_type_definitions()
        idx = await client.get_namespace_index(NS)
        plant = Plant(client, idx, args, np.random.default_rng(args.seed), pid)
        start = await plant.run(args.picks)
        return plant, start


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", default=str(DEFAULT_SCENARIO))
    parser.add_argument("--picks", type=int, default=1000, help="objects to place (default 1000)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the orders")
    parser.add_argument("--operator", type=float, default=15.0, help="s before an operator takes a handed-off item")
    parser.add_argument("--bin-swap", type=float, default=5.0, help="s before a full tote is swapped (a conveyor's "
                        "tote exchange)")
    args = parser.parse_args()
    with socket.socket() as s:
        s.bind(("127.0.0.4", 0))
        url = f"opc.tcp://127.0.0.4:{s.getsockname()[1]}"
    report_dir = Path(tempfile.mkdtemp(prefix="shift_"))
    wall = time.perf_counter()
    log = report_dir / "serve.log"
    with log.open("w") as out:
        server = subprocess.Popen([sys.executable, "-m", "cell.cli", "serve", args.scenario, "--opcua", url, "--speed",
                                   "max", "--report", str(report_dir)], cwd=ROOT, stdout=out, stderr=subprocess.STDOUT,
                                  text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        while "serving " not in log.read_text():
            if server.poll() is not None:
                raise SystemExit(f"pickcell serve ended:\n{log.read_text()}")
            time.sleep(0.2)
        plant, start_clock = asyncio.run(shift(args, url, server.pid))
        rss_end = rss_mb(server.pid)
    finally:
        server.send_signal(signal.SIGTERM)  # the server stops the cell and writes its report
        try:
            server.wait(timeout=120)
        except subprocess.TimeoutExpired:
            server.kill()
        print("".join(log.read_text().splitlines(True)[-3:]), end="", file=sys.stderr)
    report = json.loads((report_dir / "report.json").read_text())
    line = report["line"]
    sim = report["sim_seconds"] - start_clock
    picks = line["picks"]
    waiting = {state: round(t, 1) for state, t in report["state_seconds"].items() if state in WAITING}
    compute = line["compute_seconds"] or 0.0
    moving = report["state_seconds"].get("Execute", 0.0) - compute
    orders = line["orders_ended"]
    method = np.asarray(plant.method_ms)
    result = {
        "scenario": report["scenario"], "operator_s": args.operator, "bin_swap_s": args.bin_swap,
        "picks": picks, "picks_per_hour": round(picks / sim * 3600, 1),
        "motion_only_picks_per_hour": round(picks / moving * 3600, 1), "sim_seconds": round(sim, 1),
        "compute_seconds": round(compute, 1), "waiting_seconds": waiting,
        "orders_completed": orders.get("Completed", 0), "orders_failed": orders.get("Failed", 0),
        "handoffs": len(line["handoffs"]), "totes": line["totes"],
        "bins_emptied": plant.bins_emptied, "state_seconds": report["state_seconds"],
        "pushes": report["pushes"], "lift_attempts": report["lift_attempts"],
        "failed_lifts": report["lift_attempts"] - report["lifts_succeeded"], "objects_total": report["objects_total"],
        **accounting(report),
        "rss_mb_at_100": round(plant.rss_at_100, 1) if plant.rss_at_100 else None,
        "rss_growth_mb": round(rss_end - plant.rss_at_100, 1) if plant.rss_at_100 else None,
        "method_roundtrip_p50_ms": round(float(np.percentile(method, 50)), 2),
        "method_roundtrip_p99_ms": round(float(np.percentile(method, 99)), 2),
        "method_roundtrip_max_ms": round(float(method.max()), 2), "method_calls": len(method),
        "read_roundtrip_p99_ms": round(float(np.percentile(plant.read_ms, 99)), 2),
        "wall_seconds": round(time.perf_counter() - wall, 1),
    }
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
