"""Independent model of the radio link of 7.2.5.1: encoder (for the simulator) and receiver
(the twin of firmware/src/radio.c, written from the thesis table, not from the C code).

Wire format (docs/radio.md):

* Manchester code of the thesis, 1 -> chips ``01``, 0 -> ``10``.  A raw UART byte carries
  four data bits as four chip pairs, MSB first; a data byte is two raw bytes, high nibble
  first.  ``00`` and ``11`` are violations.
* A frame is the start byte (``K_RADIO_START_BYTE``) and the 72-bit packet.  Packet bit i is
  bit ``7 - i % 8`` of byte ``i // 8``; bits 0-7 are the command; fields are MSB first.
* The receiver searches for the start byte in the sliding window of the last two decoded
  nibbles, takes the next 18 nibbles as the packet, and starts afresh after a packet or a
  violation.  A violation in a packet drops it (``"manchester"``), one while searching is
  line noise (``"noise"``).
* Validation: unknown command, reserved bits (every bit no field uses must be 0), then the
  fields in bit order; the first failing check names the reason.

Every limit comes from the generated configuration (``iqp.config``), nothing physical is
written here.  Reasons are the strings of ``REASONS``; the C codes are
``RADIO_REASON_<NAME>`` (``RADIO_OK`` for ``"ok"``).
"""
from __future__ import annotations

import dataclasses
import sys
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, NamedTuple

try:
    from iqp import config
except ImportError:  # used outside pytest / make: find tools/ beside this package
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
    from iqp import config

REASONS = ("ok", "noise", "manchester", "unknown_command", "reserved_bits", "speed_range",
           "off_field", "angle_range", "obstacle_number")
"""Every outcome of the receiver except 'nothing yet'."""

COMMANDS = {0: "stop", 1: "wheel_speeds", 2: "odometry_cw", 3: "odometry_ccw", 4: "goto",
            5: "vision_pose", 6: "latency_test", 7: "vision_obstacle", 8: "square",
            9: "sensor_use"}

COMMAND_BITS = range(0, 8)

# The decoded command: the field names of radio_cmd_t; a command sets only its own.
CMD_FIELDS = ("cmd", "avoid", "use_compass", "use_accel", "use_global_vision",
              "use_local_vision", "left_mm_s", "right_mm_s", "x_mm", "y_mm", "theta_decideg",
              "number")


@dataclasses.dataclass(frozen=True)
class Field:
    """One field of the thesis table: packet bits first..last (inclusive), MSB first.

    ``check`` names the validation applied to its raw value: ``speed`` (magnitude of a wheel
    speed), ``x`` / ``y`` (on the field), ``angle`` (orientation), ``obstacle`` (number).
    """

    name: str
    first: int
    last: int
    check: str | None = None

    @property
    def width(self) -> int:
        return self.last - self.first + 1

    @property
    def bits(self) -> range:
        return range(self.first, self.last + 1)


_F = Field
# The table of 7.2.5.1, one entry per command.
LAYOUT: dict[int, tuple[Field, ...]] = {
    0: (),
    1: (_F("left_sign", 8, 8), _F("left_speed", 9, 23, "speed"),
        _F("right_sign", 24, 24), _F("right_speed", 25, 39, "speed")),
    2: (),
    3: (),
    4: (_F("x_mm", 8, 23, "x"), _F("y_mm", 24, 39, "y"), _F("theta_decideg", 40, 54, "angle"),
        _F("avoid", 55, 55)),
    5: (_F("x_mm", 8, 21, "x"), _F("y_mm", 22, 35, "y"), _F("theta_decideg", 36, 50, "angle")),
    6: (),
    7: (_F("number", 8, 23, "obstacle"), _F("x_mm", 24, 39, "x"), _F("y_mm", 40, 55, "y")),
    8: (_F("avoid", 8, 8),),
    9: (_F("use_compass", 8, 8), _F("use_accel", 9, 9), _F("use_global_vision", 10, 10),
        _F("use_local_vision", 11, 11)),
}

_CHECK_REASON = {"speed": "speed_range", "x": "off_field", "y": "off_field",
                 "angle": "angle_range", "obstacle": "obstacle_number"}

# Signed wheel speeds of command 1: name -> (sign field, magnitude field).
_SIGNED = {"left_mm_s": ("left_sign", "left_speed"), "right_mm_s": ("right_sign", "right_speed")}


@dataclasses.dataclass(frozen=True)
class Limits:
    """The constants of ranges.toml the radio uses, as integers."""

    start_byte: int
    packet_bits: int
    speed_max: int  # largest accepted wheel speed magnitude, mm/s
    field_x_mm: int
    field_y_mm: int
    angle_raw_max: int  # largest accepted orientation, 0.1 deg
    obstacle_max: int  # obstacle numbers 0 .. obstacle_max - 1

    @property
    def packet_bytes(self) -> int:
        return self.packet_bits // 8

    @classmethod
    def from_config(cls, res: config.Resolved | None = None) -> Limits:
        """From the resolved ranges.toml (any configuration: these are exact integers)."""
        res = res or config.resolve(config.parse_q_overrides([]))
        return cls(start_byte=res.const("radio_start_byte"),
                   packet_bits=res.const("radio_packet_bits"),
                   speed_max=res.const("wheel_speed_field_max"),
                   field_x_mm=res.const("field_x_mm"), field_y_mm=res.const("field_y_mm"),
                   angle_raw_max=res.const("angle_raw_max"),
                   obstacle_max=res.const("obstacle_max"))

    @classmethod
    def from_firmware(cls, fw: Any) -> Limits:
        """From a loaded binding (iqp.binding.load()): the constants the C code sees."""
        return cls(start_byte=fw.k("radio_start_byte"), packet_bits=fw.k("radio_packet_bits"),
                   speed_max=fw.k("wheel_speed_field_max"), field_x_mm=fw.k("field_x_mm"),
                   field_y_mm=fw.k("field_y_mm"), angle_raw_max=fw.k("angle_raw_max"),
                   obstacle_max=fw.k("obstacle_max"))

    def accepts(self, check: str, value: int) -> bool:
        """Whether a raw field value passes its check."""
        if check == "speed":
            return value <= self.speed_max
        if check == "x":
            return 0 <= value <= self.field_x_mm
        if check == "y":
            return 0 <= value <= self.field_y_mm
        if check == "angle":
            return 0 <= value <= self.angle_raw_max
        if check == "obstacle":
            return 0 <= value < self.obstacle_max
        raise ValueError(f"unknown check {check!r}")


_DEFAULT_LIMITS: Limits | None = None


def default_limits() -> Limits:
    """The limits of the default configuration (computed once)."""
    global _DEFAULT_LIMITS
    if _DEFAULT_LIMITS is None:
        _DEFAULT_LIMITS = Limits.from_config()
    return _DEFAULT_LIMITS


# ---- packets -------------------------------------------------------------------------------

def used_bits(cmd: int, layout: Mapping[int, tuple[Field, ...]] = LAYOUT) -> set[int]:
    """Packet bits a (known) command uses: the command byte and its fields."""
    used = set(COMMAND_BITS)
    for f in layout[cmd]:
        used.update(f.bits)
    return used


def _bits_to_bytes(bits: list[int]) -> bytes:
    return bytes(int("".join(map(str, bits[k:k + 8])), 2) for k in range(0, len(bits), 8))


def encode_packet(cmd: int, *, extra_bits: Iterable[int] = (), limits: Limits | None = None,
                  **fields: int) -> bytes:
    """The packet bytes of a command.

    ``fields`` are the raw fields of the table (``x_mm``, ``left_sign``, ``left_speed``, ...)
    or, for command 1, the signed ``left_mm_s`` / ``right_mm_s``.  A value must fit its field
    but need not be valid (an orientation of 3276.7 deg can be sent).  ``extra_bits`` are
    packet bit numbers set to 1 on top (reserved bits, corruption).  Unknown commands
    (above 9) carry no fields.
    """
    limits = limits or default_limits()
    if not 0 <= cmd <= 255:
        raise ValueError(f"command {cmd} is not a byte")
    raw = dict(fields)
    for signed, (sign, mag) in _SIGNED.items():
        if signed in raw:
            if cmd != 1:
                raise ValueError(f"{signed} belongs to command 1")
            v = raw.pop(signed)
            raw.setdefault(sign, 1 if v < 0 else 0)
            raw.setdefault(mag, abs(v))
    layout = {f.name: f for f in LAYOUT.get(cmd, ())}
    unknown = set(raw) - set(layout)
    if unknown:
        raise ValueError(f"command {cmd} has no field(s) {sorted(unknown)}")
    bits = [0] * limits.packet_bits
    for i, b in enumerate(f"{cmd:08b}"):
        bits[i] = int(b)
    for name, value in raw.items():
        f = layout[name]
        if not 0 <= value < (1 << f.width):
            raise ValueError(f"{name} = {value} does not fit {f.width} bits")
        for i, b in zip(f.bits, f"{value:0{f.width}b}"):
            bits[i] = int(b)
    for i in extra_bits:
        bits[i] = 1
    return _bits_to_bytes(bits)


def parse(packet: bytes, limits: Limits | None = None,
          layout: Mapping[int, tuple[Field, ...]] = LAYOUT) -> tuple[str, dict[str, int]]:
    """Validate a packet: ``("ok", fields)`` with every field of ``CMD_FIELDS`` (those the
    command does not carry 0), or ``(reason, {})``."""
    limits = limits or default_limits()
    if len(packet) != limits.packet_bytes:
        raise ValueError(f"a packet has {limits.packet_bytes} bytes, not {len(packet)}")
    bits = "".join(f"{b:08b}" for b in packet)  # bits[i] is packet bit i
    cmd = int(bits[:8], 2)
    if cmd not in layout:
        return "unknown_command", {}
    used = used_bits(cmd, layout)
    if any(bit == "1" for i, bit in enumerate(bits) if i not in used):
        return "reserved_bits", {}
    raw: dict[str, int] = {}
    for f in sorted(layout[cmd], key=lambda f: f.first):
        raw[f.name] = int(bits[f.first:f.last + 1], 2)
        if f.check is not None and not limits.accepts(f.check, raw[f.name]):
            return _CHECK_REASON[f.check], {}
    out = dict.fromkeys(CMD_FIELDS, 0)
    out["cmd"] = cmd
    parts = {part for pair in _SIGNED.values() for part in pair}
    for name, value in raw.items():
        if name not in parts:
            out[name] = value
    for signed, (sign, mag) in _SIGNED.items():
        if mag in raw:
            out[signed] = -raw[mag] if raw[sign] else raw[mag]
    return "ok", out


# ---- the line code and frames ---------------------------------------------------------------

def manchester_encode(data: bytes) -> bytes:
    """Two raw bytes per data byte: each bit, MSB first, as the chips 01 (1) or 10 (0)."""
    chips = "".join("01" if b == "1" else "10" for byte in data for b in f"{byte:08b}")
    return bytes(int(chips[k:k + 8], 2) for k in range(0, len(chips), 8))


def manchester_decode_byte(raw: int) -> int | None:
    """The data nibble of one raw byte, or None if a chip pair is 00 or 11."""
    chips = f"{raw:08b}"
    nibble = 0
    for k in range(0, 8, 2):
        pair = chips[k:k + 2]
        if pair not in ("01", "10"):
            return None
        nibble = 2 * nibble + (pair == "01")
    return nibble


def frame(packet: bytes, limits: Limits | None = None) -> bytes:
    """What goes on the air: the start byte and the packet, Manchester coded."""
    limits = limits or default_limits()
    if len(packet) != limits.packet_bytes:
        raise ValueError(f"a packet has {limits.packet_bytes} bytes, not {len(packet)}")
    return manchester_encode(bytes([limits.start_byte]) + packet)


def command_frame(cmd: int, limits: Limits | None = None, **fields: int) -> bytes:
    """frame(encode_packet(cmd, **fields)): a command as raw bytes for the simulator."""
    return frame(encode_packet(cmd, limits=limits, **fields), limits)


# ---- the receiver ---------------------------------------------------------------------------

class Event(NamedTuple):
    """Something the framing layer reports at raw byte ``index``: ``kind`` is ``"packet"``
    (then ``packet`` holds its bytes), ``"manchester"`` or ``"noise"``."""

    index: int
    kind: str
    packet: bytes | None = None


class Outcome(NamedTuple):
    """The result of a packet or a dropped byte at raw byte ``index``: a reason of
    ``REASONS``; ``fields`` as parse() gives them (empty unless ``"ok"``)."""

    index: int
    reason: str
    fields: dict[str, int]


def decode_stream(raw: bytes, limits: Limits | None = None) -> list[Event]:
    """Run the framing layer over a raw byte stream that starts with an idle receiver."""
    limits = limits or default_limits()
    need = 2 * limits.packet_bytes  # nibbles of a packet
    events: list[Event] = []
    window: list[int] = []  # searching: the last decoded nibbles (at most two)
    payload: list[int] | None = None  # in a packet: its nibbles so far
    for index, byte in enumerate(raw):
        nibble = manchester_decode_byte(byte)
        if nibble is None:
            events.append(Event(index, "noise" if payload is None else "manchester"))
            window, payload = [], None
            continue
        if payload is None:
            window = (window + [nibble])[-2:]
            if len(window) == 2 and (window[0] << 4 | window[1]) == limits.start_byte:
                window, payload = [], []
            continue
        payload.append(nibble)
        if len(payload) == need:
            data = bytes(hi << 4 | lo for hi, lo in zip(payload[0::2], payload[1::2]))
            events.append(Event(index, "packet", data))
            window, payload = [], None
    return events


def receive(raw: bytes, limits: Limits | None = None) -> list[Outcome]:
    """decode_stream() with every packet parsed: what radio_receive() reports, byte by byte."""
    limits = limits or default_limits()
    out: list[Outcome] = []
    for ev in decode_stream(raw, limits):
        if ev.kind == "packet":
            assert ev.packet is not None
            reason, fields = parse(ev.packet, limits)
            out.append(Outcome(ev.index, reason, fields))
        else:
            out.append(Outcome(ev.index, ev.kind, {}))
    return out


def tally(outcomes: Iterable[Outcome]) -> dict[str, int]:
    """Counts per reason (every name of REASONS present), as radio_stats_t keeps them."""
    counts = dict.fromkeys(REASONS, 0)
    for o in outcomes:
        counts[o.reason] += 1
    return counts
