"""RTDE protocol version 2 as a UR controller speaks it: packet framing, field types, payload codecs.

Facts the emulator relies on (from Universal Robots' RTDE guide and checked against the
``ur-rtde`` 1.6.5 client):

- Every packet starts with a 3-byte big-endian header ``>HB``: the packet size *including* the
  header, then the packet type (an ASCII letter).  Payloads are big-endian.
- TCP is a byte stream: one ``recv`` may hold half a packet or several; :class:`PacketReader`
  reassembles them.
- ``V`` (request protocol version: uint16 -> uint8 accepted), ``v`` (controller version: four
  uint32 major, minor, bugfix, build), ``O`` (output setup: double frequency + comma-separated
  names -> uint8 recipe id + comma-separated types), ``I`` (input setup: names -> uint8 recipe id +
  types), ``S``/``P`` (start/pause -> uint8 accepted), ``U`` (data package: uint8 recipe id, then
  the fields in recipe order), ``M`` (text message: uint8 length + text, uint8 length + source,
  uint8 warning level).
- A name the controller does not know is answered with the type ``NOT_FOUND``; an input field
  another client already writes is answered with ``IN_USE``.  Either makes the client refuse the
  recipe.
- The client decodes ``U`` packets with its own name->type table, so :data:`OUTPUT_TYPES` and
  :data:`INPUT_TYPES` must use exactly the real controller's types.
"""

from __future__ import annotations

import struct
from collections.abc import Iterator, Sequence

__all__ = [
    "HEADER",
    "INPUT_TYPES",
    "OUTPUT_TYPES",
    "PacketReader",
    "Type",
    "decode_values",
    "encode_packet",
    "encode_text_message",
    "encode_values",
]

HEADER = struct.Struct(">HB")


class Type:
    """RTDE packet type bytes."""

    REQUEST_PROTOCOL_VERSION = ord("V")
    GET_URCONTROL_VERSION = ord("v")
    TEXT_MESSAGE = ord("M")
    DATA_PACKAGE = ord("U")
    CONTROL_PACKAGE_SETUP_OUTPUTS = ord("O")
    CONTROL_PACKAGE_SETUP_INPUTS = ord("I")
    CONTROL_PACKAGE_START = ord("S")
    CONTROL_PACKAGE_PAUSE = ord("P")


#: struct format (without byte order) of each RTDE field type.
FORMATS: dict[str, str] = {
    "BOOL": "?",
    "UINT8": "B",
    "UINT32": "I",
    "UINT64": "Q",
    "INT32": "i",
    "DOUBLE": "d",
    "VECTOR3D": "3d",
    "VECTOR6D": "6d",
    "VECTOR6INT32": "6i",
    "VECTOR6UINT32": "6I",
}


def _output_types() -> dict[str, str]:
    v6 = "VECTOR6D"
    types = {name: v6 for name in (
        "target_q", "target_qd", "target_qdd", "target_current", "target_moment", "actual_q", "actual_qd",
        "actual_qdd", "actual_current", "actual_current_as_torque", "actual_moment", "actual_current_window",
        "joint_control_output", "actual_TCP_pose", "actual_TCP_speed", "actual_TCP_force", "target_TCP_pose",
        "target_TCP_speed", "joint_temperatures", "actual_joint_voltage", "payload_inertia", "ft_raw_wrench",
    )}
    types.update({name: "DOUBLE" for name in (
        "timestamp", "actual_execution_time", "speed_scaling", "target_speed_fraction", "actual_momentum",
        "actual_main_voltage", "actual_robot_voltage", "actual_robot_current", "standard_analog_input0",
        "standard_analog_input1", "standard_analog_output0", "standard_analog_output1", "io_current",
        "euromap67_24V_voltage", "euromap67_24V_current", "tool_analog_input0", "tool_analog_input1",
        "tool_output_current", "tool_temperature", "tcp_force_scalar", "payload", "joint_position_deviation_ratio",
        "collision_detection_ratio",
    )})
    types.update({name: "UINT32" for name in (
        "runtime_state", "robot_status_bits", "safety_status_bits", "analog_io_types", "euromap67_input_bits",
        "euromap67_output_bits", "tool_mode", "tool_analog_input_types", "output_bit_registers0_to_31",
        "output_bit_registers32_to_63", "input_bit_registers0_to_31", "input_bit_registers32_to_63",
        "script_control_line", "time_scale_source",
    )})
    types.update({name: "INT32" for name in ("robot_mode", "safety_mode", "safety_status", "tool_output_voltage")})
    types.update({name: "UINT8" for name in (
        "tool_output_mode", "tool_digital_output0_mode", "tool_digital_output1_mode",
    )})
    types.update({
        "actual_digital_input_bits": "UINT64",
        "actual_digital_output_bits": "UINT64",
        "joint_mode": "VECTOR6INT32",
        "actual_tool_accelerometer": "VECTOR3D",
        "elbow_position": "VECTOR3D",
        "elbow_velocity": "VECTOR3D",
        "payload_cog": "VECTOR3D",
    })
    return {**types, **_registers("output"), **_registers("input")}


def _input_types() -> dict[str, str]:
    types = {
        "speed_slider_mask": "UINT32",
        "speed_slider_fraction": "DOUBLE",
        "standard_digital_output_mask": "UINT8",
        "standard_digital_output": "UINT8",
        "configurable_digital_output_mask": "UINT8",
        "configurable_digital_output": "UINT8",
        "tool_digital_output_mask": "UINT8",
        "tool_digital_output": "UINT8",
        "standard_analog_output_mask": "UINT8",
        "standard_analog_output_type": "UINT8",
        "standard_analog_output_0": "DOUBLE",
        "standard_analog_output_1": "DOUBLE",
        "input_bit_registers0_to_31": "UINT32",
        "input_bit_registers32_to_63": "UINT32",
        "external_force_torque": "VECTOR6D",
    }
    return {**types, **_registers("input")}


def _registers(prefix: str) -> dict[str, str]:
    """The general purpose registers ``{prefix}_bit_register_64..127``, ``_int_register_0..47`` and
    ``_double_register_0..47`` (``prefix`` "input" or "output") and their types."""
    types = {f"{prefix}_bit_register_{i}": "BOOL" for i in range(64, 128)}
    for i in range(48):
        types[f"{prefix}_int_register_{i}"] = "INT32"
        types[f"{prefix}_double_register_{i}"] = "DOUBLE"
    return types


#: Fields a client may read (``O`` recipes), name -> RTDE type.
OUTPUT_TYPES: dict[str, str] = _output_types()
#: Fields a client may write (``I`` recipes), name -> RTDE type.
INPUT_TYPES: dict[str, str] = _input_types()


def _struct_for(types: Sequence[str]) -> struct.Struct:
    return struct.Struct(">" + "".join(FORMATS[t] for t in types))


def encode_packet(kind: int, payload: bytes = b"") -> bytes:
    """One framed packet: header (size including the header, type) + payload."""
    return HEADER.pack(HEADER.size + len(payload), kind) + payload


def encode_values(types: Sequence[str], values: Sequence[object]) -> bytes:
    """Payload bytes of ``values`` (vectors as sequences) in the RTDE ``types`` given."""
    flat: list[object] = []
    for t, v in zip(types, values, strict=True):
        if t.startswith("VECTOR"):
            flat.extend(v)  # type: ignore[arg-type]
        else:
            flat.append(v)
    return _struct_for(types).pack(*flat)


def decode_values(types: Sequence[str], payload: bytes) -> list[object]:
    """Values (vectors as tuples) of ``payload`` in the RTDE ``types``; ValueError if the size is wrong."""
    s = _struct_for(types)
    if len(payload) != s.size:
        raise ValueError(f"data package of {len(payload)} bytes, recipe {list(types)} needs {s.size}")
    flat = list(s.unpack(payload))
    out: list[object] = []
    for t in types:
        n = {"VECTOR3D": 3, "VECTOR6D": 6, "VECTOR6INT32": 6, "VECTOR6UINT32": 6}.get(t, 1)
        if n == 1:
            out.append(flat.pop(0))
        else:
            out.append(tuple(flat[:n]))
            del flat[:n]
    return out


def encode_text_message(message: str, source: str, level: int) -> bytes:
    """An ``M`` packet (protocol 2): level 0 exception, 1 error, 2 warning, 3 info."""
    m, s = message.encode()[:255], source.encode()[:255]
    return encode_packet(Type.TEXT_MESSAGE, bytes([len(m)]) + m + bytes([len(s)]) + s + bytes([level]))


class PacketReader:
    """Reassembles framed packets from an RTDE byte stream (one ``recv`` is not one packet)."""

    def __init__(self, max_packet: int = 65535) -> None:
        self._buffer = bytearray()
        self._max = max_packet

    def feed(self, data: bytes) -> Iterator[tuple[int, bytes]]:
        """Add received bytes; yield every complete (type, payload) now available."""
        self._buffer.extend(data)
        while len(self._buffer) >= HEADER.size:
            size, kind = HEADER.unpack_from(self._buffer)
            if size < HEADER.size or size > self._max:
                raise ValueError(f"malformed RTDE header: size {size}, type {kind}")
            if len(self._buffer) < size:
                return
            payload = bytes(self._buffer[HEADER.size:size])
            del self._buffer[:size]
            yield kind, payload

    @property
    def wanted(self) -> int:
        """Bytes still missing from the next packet (its header first), so that a reader can stop
        each read at a packet's end."""
        if len(self._buffer) < HEADER.size:
            return HEADER.size - len(self._buffer)
        size, _ = HEADER.unpack_from(self._buffer)
        return max(size - len(self._buffer), 1)

    @property
    def pending(self) -> int:
        """Bytes received but not yet part of a complete packet."""
        return len(self._buffer)
