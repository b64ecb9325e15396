"""``pickcell serve`` end to end: the real asyncua client against the served cell on 127.0.0.x.

The state machine's rules are tested on the Line (test_line_host.py); here, that the adapter maps
each method and each refusal to the OPC UA status, that the values follow the cell, that the
security rules hold, and that the server's death leaves the cell stopped."""

from __future__ import annotations

import asyncio
import os
import queue
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

asyncua = pytest.importorskip("asyncua")
from asyncua import Client, ua  # noqa: E402

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "line" / "toy_blocks.yaml"
NS = "urn:pickcell:line"


class Served:
    """A ``pickcell serve`` process and what it printed."""

    def __init__(self, host: str, *args: str, stdin: str | None = None) -> None:
        with socket.socket() as s:
            s.bind((host, 0))
            port = s.getsockname()[1]
        self.url = f"opc.tcp://{host}:{port}"
        env = {**os.environ, "PYTHONUNBUFFERED": "1", "OMP_NUM_THREADS": "1"}
        self.proc = subprocess.Popen([sys.executable, "-m", "cell.cli", "serve", str(SCENARIO), "--opcua", self.url,
                                      *args], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                     env=env)
        self.lines: queue.Queue[str] = queue.Queue()
        self.output: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()
        self.wait_for("serving ", 120)

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.output.append(line)
            self.lines.put(line)

    def wait_for(self, text: str, timeout: float) -> str:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                line = self.lines.get(timeout=0.5)
            except queue.Empty:
                if self.proc.poll() is not None:
                    break
                continue
            if text in line:
                return line
        raise AssertionError(f"no {text!r} from pickcell serve:\n{''.join(self.output)}")

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait(10)


async def node(client: Client, name: str):
    idx = await client.get_namespace_index(NS)
    return client.get_node(ua.NodeId(f"PickCell.{name}", idx))


async def call(client: Client, name: str, *args) -> None:
    idx = await client.get_namespace_index(NS)
    parent = ".".join(name.split(".")[:-1]) or None
    obj = client.get_node(ua.NodeId("PickCell" + (f".{parent}" if parent else ""), idx))
    method = client.get_node(ua.NodeId(f"PickCell.{name}", idx))
    await obj.call_method(method, *args)


async def refused(client: Client, name: str, *args) -> str:
    """The status name of a refused call."""
    try:
        await call(client, name, *args)
    except ua.UaStatusCodeError as error:
        return type(error).__name__
    raise AssertionError(f"{name}{args} was not refused")


async def wait_value(client: Client, name: str, wanted, timeout: float = 60.0) -> None:
    """Until node ``name`` reads ``wanted`` (the nodes follow the line at 20 Hz)."""
    variable = await node(client, name)
    deadline = time.monotonic() + timeout
    while (value := await variable.read_value()) != wanted:
        assert time.monotonic() < deadline, f"{name} {value}, waited for {wanted}"
        await asyncio.sleep(0.05)


async def wait_state(client: Client, number: int, timeout: float = 60.0) -> None:
    await wait_value(client, "Status.StateCurrent", number, timeout)


def lines(*triples):
    return [ua.PickOrderLine(Class=c, Count=n, Bin=b) for c, n, b in triples]


def test_the_adapter_maps_methods_refusals_orders_and_counters_and_dies_safely():
    served = Served("127.0.0.2", "--speed", "max", "--free-compute")

    async def session() -> None:
        async with Client(served.url, timeout=10) as client:
            await client.load_data_type_definitions()
            assert await (await node(client, "Status.StateCurrent")).read_value() == 2  # Stopped
            for method in ("Start", "Hold", "Unhold", "Suspend", "Unsuspend", "Clear", "Stop"):
                assert await refused(client, method) == "BadInvalidState", method
            result = await (await node(client, "LastCommandResult")).read_value()
            assert result.startswith("Stop: BadInvalidState: Stop is not allowed in Stopped")
            for bad in (lines(("purple", 1, "A")), lines(("red", 0, "A")), lines(("red", 1, "C")),
                        ua.Variant([], ua.VariantType.ExtensionObject)):
                assert await refused(client, "JobOrderControl.Store", "o1", bad) == "BadInvalidArgument"
            await call(client, "JobOrderControl.Store", "o1", lines(("red", 1, "A")))
            assert await refused(client, "JobOrderControl.Store", "o1", lines(("red", 1, "A"))) == "BadInvalidArgument"
            assert await refused(client, "JobOrderControl.StoreAndStart", "o9", lines(("red", 1, "A"))) == \
                "BadInvalidState"  # Stopped
            assert await refused(client, "JobOrderControl.Cancel", "nope") == "BadNotFound"
            assert await refused(client, "EmptyBin", "C") == "BadInvalidArgument"
            assert await refused(client, "ConfirmHandOff", ua.Variant(7, ua.VariantType.UInt32)) == "BadNotFound"
            assert await refused(client, "SetUnitMode", ua.Variant(9, ua.VariantType.Int32)) == "BadInvalidArgument"
            await call(client, "SetUnitMode", ua.Variant(2, ua.VariantType.Int32))
            await wait_value(client, "Status.UnitModeCurrent", 2, 2.0)
            await call(client, "SetUnitMode", ua.Variant(1, ua.VariantType.Int32))
            await wait_value(client, "Status.UnitModeCurrent", 1, 2.0)
            assert await (await node(client, "Status.StateCurrent")).read_value() == 2  # nothing changed

            await call(client, "Reset")
            await wait_state(client, 4)  # Idle
            clock = await node(client, "CellClock")
            seen = set()
            for _ in range(10):  # the values follow the cell at 20 Hz: ten reads 0.1 s apart see ten values
                seen.add(await clock.read_value())
                await asyncio.sleep(0.1)
            assert len(seen) >= 8
            await call(client, "JobOrderControl.StoreAndStart", "o2", lines(("blue", 1, "B"), ("red", 1, "A")))
            await wait_state(client, 17, 120)  # Complete
            processed = {c.Name: c.Count for c in await (await node(client, "Admin.ProdProcessedCount")).read_value()}
            assert processed == {"red": 2, "green": 0, "blue": 1, "yellow": 0}
            orders = {o.JobOrderID: o for o in await (await node(client, "JobOrderControl.JobOrderList")).read_value()}
            assert orders["o1"].State == orders["o2"].State == "Completed"
            assert [(r.Class, r.Picked, r.Short) for r in orders["o2"].Lines] == [("blue", 1, 0), ("red", 1, 0)]
            assert [(b.Name, b.Count) for b in await (await node(client, "Bins")).read_value()] == [("A", 2), ("B", 1)]
            assert await (await node(client, "Admin.AccTimeSinceReset")).read_value() > 1000.0  # ms

            await call(client, "Reset")
            await wait_state(client, 4)
            await call(client, "JobOrderControl.StoreAndStart", "o3", lines(("green", 2, "A"), ("yellow", 2, "B")))
            await wait_state(client, 6)
            for method, then in (("Hold", 11), ("Unhold", 6), ("Suspend", 5), ("Unsuspend", 6)):
                await call(client, method)
                await wait_state(client, then, 30)
            await call(client, "Stop")
            await wait_state(client, 2, 30)
            await call(client, "Abort")
            await wait_state(client, 9)
            await call(client, "Clear")
            await wait_state(client, 2)
            orders = {o.JobOrderID: o for o in await (await node(client, "JobOrderControl.JobOrderList")).read_value()}
            assert (orders["o3"].State, orders["o3"].Reason) == ("Failed", "stopped")
            await call(client, "Reset")
            await wait_state(client, 4)
            await call(client, "JobOrderControl.StoreAndStart", "o4", lines(("green", 2, "A"), ("yellow", 2, "B")))
            await wait_state(client, 6)
            await asyncio.sleep(0.5)  # the arm at work

    try:
        asyncio.run(session())
        served.proc.send_signal(signal.SIGTERM)  # the server dies in the middle of an order
        assert served.proc.wait(30) == 0
        last = served.wait_for("stopped: ", 5)
        speed = float(last.split("largest joint speed ")[1].split(" ")[0])
        assert speed < 0.01, last
    finally:
        served.close()


def test_with_users_only_an_operator_may_call_and_anonymous_sessions_only_read(tmp_path, monkeypatch):
    import io

    from cell.cli import main

    cert, key = tmp_path / "server.der", tmp_path / "server.pem"
    users = tmp_path / "users.yaml"
    assert main(["serve", "--make-certificate", "--certificate", str(cert), "--private-key", str(key)]) == 0
    for name, role, password in (("ops", "operator", "s3cret"), ("eve", "viewer", "look")):
        monkeypatch.setattr(sys, "stdin", io.StringIO(password + "\n"))
        assert main(["serve", "--users", str(users), "--add-user", name, "--role", role]) == 0
    assert "s3cret" not in users.read_text() and "scrypt$" in users.read_text()
    client_cert, client_key = tmp_path / "client.der", tmp_path / "client.pem"
    from asyncua.crypto.cert_gen import setup_self_signed_certificate
    from cryptography.x509.oid import ExtendedKeyUsageOID

    asyncio.run(setup_self_signed_certificate(client_key, client_cert, "urn:pickcell:test-client", "localhost",
                                              [ExtendedKeyUsageOID.CLIENT_AUTH], {"commonName": "test client"}))
    served = Served("127.0.0.3", "--users", str(users), "--certificate", str(cert), "--private-key", str(key),
                    "--free-compute")
    security = f"Basic256Sha256,SignAndEncrypt,{client_cert},{client_key}"

    async def connect(user: str | None = None, password: str | None = None) -> Client:
        client = Client(served.url, timeout=10)
        client.application_uri = "urn:pickcell:test-client"
        await client.set_security_string(security)
        if user:
            client.set_user(user)
            client.set_password(password)
        await client.connect()
        return client

    async def session() -> None:
        with pytest.raises(Exception):  # noqa: B017 - no endpoint without security
            async with Client(served.url, timeout=5) as plain:
                await (await node(plain, "Status.StateCurrent")).read_value()
        for user, password in ((None, None), ("eve", "look")):
            client = await connect(user, password)
            try:
                assert await (await node(client, "Status.StateCurrent")).read_value() == 2
                assert await refused(client, "Reset") == "BadUserAccessDenied"
                assert await refused(client, "JobOrderControl.Cancel", "x") == "BadUserAccessDenied"
            finally:
                await client.disconnect()
        with pytest.raises(ua.UaStatusCodeError):
            await connect("ops", "wrong")
        client = await connect("ops", "s3cret")
        try:
            await call(client, "Reset")
            await wait_state(client, 4)
        finally:
            await client.disconnect()

    try:
        asyncio.run(session())
    finally:
        served.close()
