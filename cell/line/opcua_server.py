"""The OPC UA adapter of a line: PackML's object (OPC 30050's names) and ISA-95 style job control.

It translates and never decides: every method calls the :class:`~cell.line.line.Line` method a
Python host calls, and a refusal (:class:`~cell.line.orders.LineError`) comes back as its OPC UA
status (``BadInvalidState``, ``BadInvalidArgument``, ``BadNotFound``), with the message in
``PickCell/LastCommandResult`` and the server's log.  Values are copied from ``Line.status()`` every
:data:`UPDATE_PERIOD` s by the server's own asyncio loop; the line ticks on its own thread, so no
client (nor this loop) can stall the cell.

The node tree (all in the server's namespace ``urn:pickcell:line``, string node ids
``PickCell.Status.StateCurrent`` etc.; the NodeSet2 of OPC 30050 is not on disk, so the browse
names follow it without importing it)::

    Objects/PickCell
      Status/   StateCurrent (Int32, TR88 number), UnitModeCurrent (Int32), MachSpeed (Float, picks/min,
                writable by operators), CurMachSpeed (Float, picks/min), EquipmentBlocked, EquipmentStarved
      Admin/    ProdProcessedCount, ProdDefectiveCount (PackMLCountDataType[] per class), StopReason
                (PackMLAlarmDataType), Warning (PackMLAlarmDataType[]), AccTimeSinceReset (Duration, ms)
      JobOrderControl/  Store(JobOrderID, Lines), StoreAndStart(JobOrderID, Lines), Cancel(JobOrderID),
                JobOrderList (PickJobOrder[])
      Bins (PickBin[]), HandOffs (PickHandOff[]), LastCommandResult (String), CellClock (Double, s: the
                cell's clock, simulated time on a simulated cell)
      Start() Stop() Hold() Unhold() Suspend() Unsuspend() Reset() Abort() Clear()
      SetUnitMode(Mode: Int32), EmptyBin(Bin: String), ConfirmHandOff(HandOffID: UInt32), MaterialArrived()
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Callable
from datetime import datetime, timezone
from pathlib import Path

from asyncua import Server, ua
from asyncua.common.structures104 import new_struct, new_struct_field

from cell.line.line import Line, LineStatus
from cell.line.orders import LineError, Order, OrderLine
from cell.line.security import APPLICATION_URI, UserFile, opcua_access
from cell.line.states import Command

NAMESPACE = "urn:pickcell:line"
#: Seconds between two copies of the line's status into the nodes (20 Hz).
UPDATE_PERIOD = 0.05

log = logging.getLogger("pickcell.serve")

V = ua.VariantType
#: The structure types: name -> fields (name, type, is an array).
STRUCTURES: dict[str, list[tuple[str, object, bool]]] = {
    "PackMLCountDataType": [("ID", V.Int32, False), ("Name", V.String, False), ("Unit", V.String, False),
                            ("Count", V.Int32, False), ("AccCount", V.Int32, False)],
    "PackMLAlarmDataType": [("ID", V.Int32, False), ("Value", V.Int32, False), ("Message", V.String, False),
                            ("Category", V.Int32, False), ("DateTime", V.DateTime, False),
                            ("AckDateTime", V.DateTime, False), ("Trigger", V.Boolean, False)],
    "PickOrderLine": [("Class", V.String, False), ("Count", V.UInt32, False), ("Bin", V.String, False)],
    "PickOrderLineResult": [("Class", V.String, False), ("Count", V.UInt32, False), ("Bin", V.String, False),
                            ("Picked", V.UInt32, False), ("Short", V.UInt32, False), ("HandedOff", V.UInt32, False)],
    "PickJobOrder": [("JobOrderID", V.String, False), ("State", V.String, False), ("Reason", V.String, False),
                     ("Lines", "PickOrderLineResult", True)],
    "PickBin": [("Name", V.String, False), ("Count", V.UInt32, False), ("Capacity", V.UInt32, False),
                ("Full", V.Boolean, False)],
    "PickHandOff": [("ID", V.UInt32, False), ("Class", V.String, False), ("Position", V.Double, True),
                    ("Reason", V.String, False)],
}


class LineServer:
    """An asyncua server exposing one :class:`Line` (see the module docstring).

    Args:
        line: the line (it ticks on its own thread: ``line.run_in_thread``).
        url: ``opc.tcp://HOST:PORT``.
        users: the users file (None: a bench; anonymous sessions may call methods).
        secure: one endpoint, Basic256Sha256 SignAndEncrypt (needs ``certificate`` and
            ``private_key``); else one endpoint without security.
        trust: a folder of the client certificates to accept (secure only; None: any client certificate).
    """

    def __init__(self, line: Line, url: str, users: UserFile | None = None, secure: bool = False,
                 certificate: Path | None = None, private_key: Path | None = None, trust: Path | None = None) -> None:
        self.line, self.url, self.users, self.secure = line, url, users, secure
        self.certificate, self.private_key, self.trust = certificate, private_key, trust
        self.server: Server | None = None
        self.ns = 0
        self.types: dict[str, ua.NodeId] = {}
        self._nodes: dict[str, object] = {}
        self._written: dict[str, object] = {}
        self._stop_reason: tuple[int, str] | None = None
        self._alarm_time = datetime.now(timezone.utc)

    # -- building -----------------------------------------------------------------------------------------
    async def start(self) -> None:
        manager, rules = opcua_access(self.users if self.secure else None)
        server = Server(user_manager=manager)
        await server.init()
        server.set_endpoint(self.url)
        server.set_server_name("pickcell line")
        await server.set_application_uri(APPLICATION_URI)
        if self.secure:
            await server.load_certificate(str(self.certificate))
            await server.load_private_key(str(self.private_key))
            server.set_security_policy([ua.SecurityPolicyType.Basic256Sha256_SignAndEncrypt], permission_ruleset=rules)
            server.set_identity_tokens([ua.AnonymousIdentityToken, ua.UserNameIdentityToken])
            if self.trust is not None:
                await self._trust_only(server)
        else:
            server.set_security_policy([ua.SecurityPolicyType.NoSecurity], permission_ruleset=rules)
            server.set_identity_tokens([ua.AnonymousIdentityToken])  # a bench: no passwords in the clear
        self.ns = await server.register_namespace(NAMESPACE)
        for name, fields in STRUCTURES.items():
            members = [new_struct_field(f, self.types[t] if isinstance(t, str) else t, array=a) for f, t, a in fields]
            node, _ = await new_struct(server, ua.NodeId(f"DataType.{name}", self.ns), name, members)
            self.types[name] = node.nodeid
        await server.load_data_type_definitions()
        self.server = server
        await self._build()
        await self._update(self.line.status())
        await server.start()

    async def _trust_only(self, server: Server) -> None:
        from asyncua.crypto.truststore import TrustStore
        from asyncua.crypto.validator import CertificateValidator, CertificateValidatorOptions

        store = TrustStore([Path(self.trust)], [])
        await store.load()
        server.set_certificate_validator(CertificateValidator(
            CertificateValidatorOptions.TRUSTED_VALIDATION | CertificateValidatorOptions.PEER_CLIENT, store))

    async def _build(self) -> None:
        ns, objects = self.ns, self.server.nodes.objects
        cell = await objects.add_object(ua.NodeId("PickCell", ns), ua.QualifiedName("PickCell", ns))
        status = await cell.add_object(ua.NodeId("PickCell.Status", ns), ua.QualifiedName("Status", ns))
        admin = await cell.add_object(ua.NodeId("PickCell.Admin", ns), ua.QualifiedName("Admin", ns))
        jobs = await cell.add_object(ua.NodeId("PickCell.JobOrderControl", ns), ua.QualifiedName("JobOrderControl", ns))
        for name, value, kind in (("StateCurrent", 0, V.Int32), ("UnitModeCurrent", 0, V.Int32),
                                  ("MachSpeed", 0.0, V.Float), ("CurMachSpeed", 0.0, V.Float),
                                  ("EquipmentBlocked", False, V.Boolean), ("EquipmentStarved", False, V.Boolean)):
            await self._variable(status, "Status", name, value, kind)
        await self._nodes["Status.MachSpeed"].set_writable()
        for name, dtype, array in (("ProdProcessedCount", "PackMLCountDataType", True),
                                   ("ProdDefectiveCount", "PackMLCountDataType", True),
                                   ("StopReason", "PackMLAlarmDataType", False),
                                   ("Warning", "PackMLAlarmDataType", True)):
            await self._variable(admin, "Admin", name, [] if array else self._alarm(0, ""), V.ExtensionObject,
                                 self.types[dtype], array)
        await self._variable(admin, "Admin", "AccTimeSinceReset", 0.0, V.Double, ua.NodeId(ua.ObjectIds.Duration))
        await self._variable(jobs, "JobOrderControl", "JobOrderList", [], V.ExtensionObject, self.types["PickJobOrder"],
                             True)
        await self._variable(cell, "", "Bins", [], V.ExtensionObject, self.types["PickBin"], True)
        await self._variable(cell, "", "HandOffs", [], V.ExtensionObject, self.types["PickHandOff"], True)
        await self._variable(cell, "", "LastCommandResult", "", V.String)
        await self._variable(cell, "", "CellClock", 0.0, V.Double)

        line = self.line
        for command in Command:
            await self._method(cell, command.label, lambda c=command: line.command(c))
        await self._method(cell, "SetUnitMode", line.set_unit_mode, [("Mode", V.Int32)])
        await self._method(cell, "EmptyBin", line.empty_bin, [("Bin", V.String)])
        await self._method(cell, "ConfirmHandOff", line.confirm_handoff, [("HandOffID", V.UInt32)])
        await self._method(cell, "MaterialArrived", line.material_arrived)
        order_args = [("JobOrderID", V.String), ("Lines", self.types["PickOrderLine"], True)]
        await self._method(jobs, "Store", lambda i, lines: line.store(_order(i, lines)), order_args)
        await self._method(jobs, "StoreAndStart", lambda i, lines: line.store_and_start(_order(i, lines)), order_args)
        await self._method(jobs, "Cancel", line.cancel, [("JobOrderID", V.String)])

    async def _variable(self, parent, path: str, name: str, value, kind, datatype=None, array: bool = False) -> None:
        key = f"{path}.{name}" if path else name
        nodeid = ua.NodeId(f"PickCell.{key}", self.ns)
        variant = ua.Variant(value, kind, is_array=array) if array else ua.Variant(value, kind)
        node = await parent.add_variable(nodeid, ua.QualifiedName(name, self.ns), variant, datatype=datatype)
        if array:
            await node.write_value_rank(1)
            await node.write_array_dimensions([0])
        self._nodes[key] = node

    async def _method(self, parent, name: str, call: Callable, inputs: list[tuple] = ()) -> None:
        arguments = []
        for arg in inputs:
            arg_name, kind, array = (*arg, False)[:3]
            argument = ua.Argument()
            argument.Name = arg_name
            argument.DataType = kind if isinstance(kind, ua.NodeId) else ua.NodeId(kind.value, 0)
            argument.ValueRank = 1 if array else -1
            argument.ArrayDimensions = [0] if array else []
            argument.Description = ua.LocalizedText(arg_name)
            arguments.append(argument)

        async def handler(parent_id, *variants):
            values = [v.Value if isinstance(v, ua.Variant) else v for v in variants]
            return await self._call(name, call, values)

        await parent.add_method(ua.NodeId(f"{parent.nodeid.Identifier}.{name}", self.ns),
                                ua.QualifiedName(name, self.ns), handler, arguments, [])

    async def _call(self, name: str, call: Callable, values: list):
        try:
            call(*values)
        except LineError as error:
            message = f"{name}: {error.status}: {error}"
            log.info(message)
            await self._nodes["LastCommandResult"].write_value(message)
            return ua.StatusCode(getattr(ua.StatusCodes, error.status))
        log.info("%s: Good", name)
        await self._nodes["LastCommandResult"].write_value(f"{name}: Good")
        return []

    # -- running --------------------------------------------------------------------------------------------
    async def run(self, stop: asyncio.Event) -> None:
        """Copy the line's status into the nodes every :data:`UPDATE_PERIOD` s until ``stop`` is set."""
        while not stop.is_set():
            await self._take_written_speed()
            await self._update(self.line.status())
            try:
                await asyncio.wait_for(stop.wait(), UPDATE_PERIOD)
            except asyncio.TimeoutError:
                pass

    async def stop(self) -> None:
        if self.server is not None:
            await self.server.stop()
            self.server = None

    async def _take_written_speed(self) -> None:
        """An operator wrote ``MachSpeed``: set it on the line (a refused value is written back)."""
        node = self._nodes["Status.MachSpeed"]
        value = await node.read_value()
        if value != self._written.get("Status.MachSpeed"):
            try:
                self.line.set_speed(float(value))
            except LineError as error:
                await self._nodes["LastCommandResult"].write_value(f"MachSpeed: {error.status}: {error}")
            self._written.pop("Status.MachSpeed", None)

    async def _update(self, st: LineStatus) -> None:
        if st.stop_reason != self._stop_reason:
            self._stop_reason, self._alarm_time = st.stop_reason, datetime.now(timezone.utc)
        s = ua
        values = {
            "Status.UnitModeCurrent": (int(st.unit_mode), V.Int32),
            "Status.MachSpeed": (float(st.mach_speed), V.Float),
            "Status.CurMachSpeed": (float(st.cur_mach_speed), V.Float),
            "Status.EquipmentBlocked": (st.blocked, V.Boolean), "Status.EquipmentStarved": (st.starved, V.Boolean),
            "Admin.ProdProcessedCount": ([s.PackMLCountDataType(c.id, c.name, c.unit, c.count, c.acc_count)
                                          for c in st.processed], None),
            "Admin.ProdDefectiveCount": ([s.PackMLCountDataType(c.id, c.name, c.unit, c.count, c.acc_count)
                                          for c in st.defective], None),
            "Admin.StopReason": (self._alarm(*st.stop_reason), V.ExtensionObject),
            "Admin.Warning": ([self._alarm(i + 1, w) for i, w in enumerate(st.warnings)], None),
            "Admin.AccTimeSinceReset": (st.time_since_reset * 1000.0, V.Double),
            "JobOrderControl.JobOrderList": ([s.PickJobOrder(o["id"], o["state"], o["reason"], [
                s.PickOrderLineResult(r["class"], r["count"], r["bin"], r["picked"], r["short"], r["handed_off"])
                for r in o["lines"]]) for o in st.orders], None),
            "Bins": ([s.PickBin(b.name, b.count, b.capacity or 0, b.full) for b in st.bins], None),
            "CellClock": (st.clock, V.Double),
            "HandOffs": ([s.PickHandOff(h.id, h.object_class or "", list(h.position or []), h.reason)
                          for h in st.handoffs], None),
            # last: a client that sees a new state reads the rest of the same snapshot already written
            "Status.StateCurrent": (int(st.state), V.Int32),
        }
        for key, (value, kind) in values.items():
            if self._written.get(key) == value:
                continue
            variant = ua.Variant(value, V.ExtensionObject, is_array=True) if kind is None else ua.Variant(value, kind)
            await self._nodes[key].write_value(variant)
            self._written[key] = value

    def _alarm(self, number: int, message: str):
        return ua.PackMLAlarmDataType(ID=number, Value=number, Message=message, Category=0, DateTime=self._alarm_time,
                                      AckDateTime=datetime(1601, 1, 1, tzinfo=timezone.utc), Trigger=bool(message))


def _order(order_id, lines) -> Order:
    """An order from a method's arguments: ``JobOrderID`` and ``PickOrderLine`` records."""
    if not isinstance(order_id, str):
        raise LineError(f"JobOrderID must be a String, not {order_id!r}")
    if not lines:
        raise LineError(f"order {order_id!r} has no lines")
    try:
        return Order.of(order_id, [OrderLine(line.Class, int(line.Count), line.Bin) for line in lines])
    except AttributeError:
        raise LineError("Lines must be PickOrderLine records (Class, Count, Bin)") from None
