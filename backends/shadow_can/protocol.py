"""handio's Shadow hand CAN protocol: the DBC, the bus configurations, bus load, the codec.

The frames live in ``configs/protocols/shadow_hand.dbc`` (every frame and signal commented there)
and the bus configurations in ``configs/protocols/shadow_can.yaml``. This module stays pure: it
turns a cycle's signal values into :class:`can.Message` objects and back, and computes bus loads;
it never opens a bus (cantools' ``Database``/``Tester`` split).

A cycle, EtherCAT-style: the host sends its command image (``Targets0-4`` + ``Sync`` on classic
CAN, ``CommandFD`` on CAN FD); on the closing frame the hand applies the demand, samples, and
sends its status image, closing it with the frame that echoes the cycle counter (``CycleStatus``
/ ``StatusFD``). Every other status frame carries the counter's low four bits (``Seq``) so a
stale frame is never mixed into a later cycle.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path

import can
import cantools
from cantools.database.can import Database
from cantools.database.can import Message as DbcMessage
from pydantic import BaseModel, ConfigDict, Field, model_validator

from handio.config import config_path, load_model
from handio.errors import ConfigError, ProtocolError

DBC_FILE = ("protocols", "shadow_hand.dbc")
PROTOCOL_FILE = ("protocols", "shadow_can.yaml")
CLASSIC_ONLY = frozenset({"socketcand"})
"""python-can interfaces that carry no CAN FD frames: their default bus configuration is
``classic``."""
MAX_BUS_LOAD = 0.70
"""The ceiling a configuration's default rate must stay under."""


class MotorFlag(enum.IntFlag):
    """Bits of a motor's FLAGS word (Shadow's 0220 palm protocol header)."""

    CURRENT_CHOKE = 0x000F
    EEPROM_WRITING = 0x0010
    LAST_CONFIG_CRC_MISMATCH = 0x0020
    LAST_CONFIG_OUT_OF_RANGE = 0x0040
    GAUGE_REZERO = 0x0080
    MOTOR_ID_INVALID = 0x0200
    NO_DEMAND = 0x0400
    """No demand for more than 20 ms: the motor halted."""
    SGL_FAULT = 0x0800
    SGR_FAULT = 0x1000
    HBRIDGE_FAULT = 0x2000
    """A3950 H-bridge nFault: motor off."""
    EEPROM_CRC_BAD = 0x4000
    OVER_TEMPERATURE = 0x8000
    """Above 60 degC: motor off."""


SERIOUS_FLAGS = MotorFlag.NO_DEMAND | MotorFlag.HBRIDGE_FAULT | MotorFlag.EEPROM_CRC_BAD | MotorFlag.OVER_TEMPERATURE
"""Flags that switch a motor off (Shadow's serious mask)."""


def flag_names(flags: int) -> tuple[str, ...]:
    """Lower-case names of the single-bit flags set in a FLAGS word (choke bits left out)."""
    return tuple(f.name.lower() for f in MotorFlag if f is not MotorFlag.CURRENT_CHOKE and f.name and flags & f)


class Demand(enum.IntEnum):
    """``Sync.Demand``: what this cycle's command image carries."""

    NONE = 0
    POSITION = 1


class BusConfig(BaseModel):
    """One supported way of carrying the protocol on CAN.

    Attributes:
        fd: CAN FD frames (bit-rate switched) instead of classic 8-byte frames.
        bitrate: nominal (arbitration) bit rate, bit/s.
        data_bitrate: FD data-phase bit rate, bit/s (FD only).
        rate_hz: the default host cycle rate, Hz.
        host_frames: the host's frames per cycle in send order; the last closes the image.
        hand_frames: the hand's frames per cycle in send order; the last carries ``Echo``.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    fd: bool
    bitrate: int = Field(gt=0)
    data_bitrate: int | None = Field(default=None, gt=0)
    rate_hz: float = Field(gt=0)
    host_frames: tuple[str, ...] = Field(min_length=1)
    hand_frames: tuple[str, ...] = Field(min_length=1)

    @model_validator(mode="after")
    def _fd_rate(self) -> BusConfig:
        if self.fd and self.data_bitrate is None:
            raise ValueError("data_bitrate is required for a CAN FD configuration")
        return self


class ProtocolConfig(BaseModel):
    """``configs/protocols/shadow_can.yaml``: bus configurations and the hand's wiring."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    default_bus: str
    buses: dict[str, BusConfig]
    motor_map: tuple[str, ...] = Field(min_length=20, max_length=20)
    sensor_channels: tuple[str, ...] = Field(min_length=24, max_length=24)
    tactile_tips: tuple[str, ...] = Field(min_length=5, max_length=5)
    tactile_electrodes: int

    @model_validator(mode="after")
    def _consistent(self) -> ProtocolConfig:
        if self.default_bus not in self.buses:
            raise ValueError(f"default_bus {self.default_bus!r} is not one of {sorted(self.buses)}")
        for field in ("motor_map", "sensor_channels"):
            names = getattr(self, field)
            if len(set(names)) != len(names):
                raise ValueError(f"{field}: duplicate names in {list(names)}")
        return self

    def bus(self, name: str | None) -> BusConfig:
        """The named bus configuration (None: the default).

        Raises:
            ConfigError: no such configuration.
        """
        name = name or self.default_bus
        if name not in self.buses:
            raise ConfigError(f"bus={name!r} is not a bus configuration; known: {sorted(self.buses)}")
        return self.buses[name]


def load_protocol(path: Path | str | None = None) -> ProtocolConfig:
    """Load the bus configurations (default: the shipped ``shadow_can.yaml``).

    Raises:
        ConfigError: missing file or bad field.
    """
    return load_model(ProtocolConfig, path or config_path(*PROTOCOL_FILE))


@lru_cache(maxsize=4)
def load_dbc(path: str | None = None) -> Database:
    """Load the protocol's DBC (default: the shipped ``shadow_hand.dbc``), strict.

    Raises:
        ConfigError: missing or unparsable file.
    """
    file = Path(path) if path else config_path(*DBC_FILE)
    try:
        db = cantools.database.load_file(str(file), strict=True)
    except (OSError, cantools.database.UnsupportedDatabaseFormatError) as exc:
        raise ConfigError(f"{file}: not a readable DBC ({exc})") from exc
    if not isinstance(db, Database):  # a diagnostics (CDD) file: no CAN frames
        raise ConfigError(f"{file}: not a CAN database (DBC)")
    return db


# -- bus load ------------------------------------------------------------------------------
def classic_frame_bits(n_bytes: int, extended: bool = False) -> int:
    """Worst-case length of a classic CAN data frame in bits, interframe space included.

    Stuff bits: one per 4 bits after the first of the stuffed region (SOF to CRC), the bound of
    Davis et al., "Controller Area Network (CAN) schedulability analysis" (2007), eq. 4.

    Raises:
        ValueError: more than 8 data bytes.
    """
    if not 0 <= n_bytes <= 8:
        raise ValueError(f"a classic CAN frame carries 0..8 bytes, got {n_bytes!r}")
    g = 54 if extended else 34  # bits exposed to stuffing besides the data
    return 8 * n_bytes + g + 13 + (g + 8 * n_bytes - 1) // 4


def fd_frame_time(n_bytes: int, bitrate: float, data_bitrate: float, extended: bool = False) -> float:
    """Worst-case duration of a bit-rate-switched CAN FD data frame, s, interframe space included.

    Arbitration phase at ``bitrate``: SOF, identifier, RRS, IDE, FDF, res, BRS (17 bits; 37
    extended), its worst-case stuff bits, and after the CRC delimiter ACK, ACK delimiter, EOF and
    IFS (12 bits). Data phase at ``data_bitrate``: ESI, DLC, data and their dynamic stuff bits, the
    stuff count (4) and CRC (17 bits up to 16 bytes, else 21) with a fixed stuff bit before each
    4-bit group of them, and the CRC delimiter.

    Raises:
        ValueError: ``n_bytes`` is not a CAN FD payload size.
    """
    if n_bytes not in (0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64):
        raise ValueError(f"{n_bytes!r} bytes is not a CAN FD payload size")
    arb = 37 if extended else 17
    dynamic = 5 + 8 * n_bytes
    stuff_arb = (arb - 1) // 4
    stuff_data = (arb + dynamic - 1) // 4 - stuff_arb
    crc = 17 if n_bytes <= 16 else 21
    fixed = (4 + crc + 3) // 4  # one before each 4-bit group of stuff count + CRC
    nominal_bits = arb + stuff_arb + 12
    data_bits = dynamic + stuff_data + 4 + crc + fixed + 1
    return nominal_bits / bitrate + data_bits / data_bitrate


def frame_time(message: DbcMessage, bus: BusConfig) -> float:
    """Worst-case time one frame of ``message`` occupies ``bus``, s."""
    if message.is_fd:
        assert bus.data_bitrate is not None
        return fd_frame_time(message.length, bus.bitrate, bus.data_bitrate, message.is_extended_frame)
    return classic_frame_bits(message.length, message.is_extended_frame) / bus.bitrate


def cycle_time(db: Database, bus: BusConfig) -> float:
    """Worst-case bus time of one full cycle (command and status images), s."""
    names = bus.host_frames + bus.hand_frames
    return sum(frame_time(db.get_message_by_name(n), bus) for n in names)


def _heartbeat_load(db: Database, bus: BusConfig) -> float:
    """Fraction of the bus the palm's heartbeat occupies (the DBC gives its cycle time, ms)."""
    heartbeat = db.get_message_by_name("Heartbeat")
    if not heartbeat.cycle_time:
        raise ConfigError("shadow_hand.dbc: the Heartbeat frame has no cycle time (GenMsgCycleTime)")
    return frame_time(heartbeat, bus) * 1000.0 / heartbeat.cycle_time


def bus_load(db: Database, bus: BusConfig, rate_hz: float) -> float:
    """Fraction of the bus a configuration occupies at ``rate_hz`` (1.0 = full), heartbeat included."""
    beat = _heartbeat_load(db, bus)
    return cycle_time(db, bus) * rate_hz + beat


def max_rate(db: Database, bus: BusConfig, ceiling: float = MAX_BUS_LOAD) -> float:
    """The highest cycle rate, Hz, that keeps the bus load at or under ``ceiling``."""
    beat = _heartbeat_load(db, bus)
    return (ceiling - beat) / cycle_time(db, bus)


# -- codec -----------------------------------------------------------------------------------
class ShadowCanCodec:
    """Cycle images to CAN frames and back, through the DBC, for one bus configuration.

    Args:
        bus: the bus configuration.
        db: the DBC (default: the shipped one).

    Raises:
        ConfigError: the configuration names a frame the DBC lacks, mixes classic and FD
            frames wrongly, or its closing frames lack ``Demand``/``Echo``.
    """

    def __init__(self, bus: BusConfig, db: Database | None = None) -> None:
        self.bus = bus
        self.db = db or load_dbc()
        try:
            self.host_messages = tuple(self.db.get_message_by_name(n) for n in bus.host_frames)
            self.hand_messages = tuple(self.db.get_message_by_name(n) for n in bus.hand_frames)
        except KeyError as exc:
            raise ConfigError(f"bus configuration names frame {exc} that the DBC lacks") from None
        for m in self.host_messages + self.hand_messages:
            if m.is_fd != bus.fd:
                raise ConfigError(f"frame {m.name}: is_fd={m.is_fd} on a bus with fd={bus.fd}")
        if "Demand" not in self.host_messages[-1].signal_tree:
            raise ConfigError(f"closing host frame {self.host_messages[-1].name} lacks Demand")
        if "Echo" not in self.hand_messages[-1].signal_tree:
            raise ConfigError(f"closing hand frame {self.hand_messages[-1].name} lacks Echo")
        self._by_id = {m.frame_id: m for m in self.db.messages}
        self.host_ids = frozenset(m.frame_id for m in self.host_messages)
        self.hand_ids = frozenset(m.frame_id for m in self.hand_messages)
        self.command_close_id = self.host_messages[-1].frame_id
        self.status_close_id = self.hand_messages[-1].frame_id
        # The frames a classic host may leave out when a cycle carries no demand.
        self.target_ids = frozenset(
            m.frame_id for m in self.host_messages[:-1] if all(s.name.startswith("Motor") for s in m.signals)
        )

    def message(self, name: str) -> DbcMessage:
        """The DBC message of that name (KeyError if none)."""
        return self.db.get_message_by_name(name)

    def encode(self, message: DbcMessage, signals: Mapping[str, float], strict: bool = True) -> can.Message:
        """One frame from the signal values it needs (extra keys are ignored).

        Args:
            message: the DBC message.
            signals: physical values by signal name.
            strict: check every value against its signal's range (off only for a sender whose
                values are range-limited by construction, to save the check's time).

        Raises:
            ProtocolError: a value is missing or outside its signal's range (names it).
        """
        try:
            data = message.encode({s.name: signals[s.name] for s in message.signals}, strict=strict)
        except KeyError as exc:
            raise ProtocolError(f"{message.name}: no value for signal {exc}") from None
        except cantools.database.EncodeError as exc:
            raise ProtocolError(f"{message.name}: {exc}") from exc
        return can.Message(
            arbitration_id=message.frame_id,
            data=data,
            is_extended_id=message.is_extended_frame,
            is_fd=message.is_fd,
            bitrate_switch=message.is_fd,
        )

    def encode_command(self, cycle: int, tactile_type: int, targets: Mapping[str, float] | None) -> list[can.Message]:
        """The host's command image for one cycle.

        Args:
            cycle: the cycle counter (taken modulo 65536).
            tactile_type: the BioTac request type of this cycle (0: none).
            targets: ``Motor00``..``Motor19`` values, rad; None for a cycle with no demand
                (classic CAN then sends the ``Sync`` alone).
        """
        signals: dict[str, float] = {
            "Cycle": cycle & 0xFFFF,
            "TactileType": tactile_type,
            "Demand": int(Demand.POSITION if targets is not None else Demand.NONE),
        }
        if targets is not None:
            signals.update(targets)
        else:
            signals.update({f"Motor{m:02d}": 0.0 for m in range(20)})
        frames = []
        for message in self.host_messages:
            if targets is None and message.frame_id in self.target_ids:
                continue
            frames.append(self.encode(message, signals))
        return frames

    def encode_status(self, cycle: int, signals: Mapping[str, float], strict: bool = True) -> list[can.Message]:
        """The hand's status image for one cycle (``Echo`` and ``Seq`` filled in from ``cycle``)."""
        full = dict(signals)
        full["Echo"] = cycle & 0xFFFF
        full["Seq"] = cycle & 0xF
        return [self.encode(m, full, strict) for m in self.hand_messages]

    def decode(self, msg: can.Message) -> tuple[DbcMessage, dict[str, float]]:
        """Decode one received frame.

        Raises:
            ProtocolError: an identifier this configuration does not use, a wrong length, or
                a payload the DBC cannot decode; the message names the identifier.
        """
        message = self._by_id.get(msg.arbitration_id)
        if message is None or msg.is_extended_id != message.is_extended_frame:
            raise ProtocolError(f"frame 0x{msg.arbitration_id:03X}: not a frame of this bus configuration")
        if len(msg.data) != message.length:
            raise ProtocolError(
                f"frame 0x{msg.arbitration_id:03X} ({message.name}): {len(msg.data)} bytes, expected {message.length}"
            )
        try:
            return message, message.decode(bytes(msg.data), decode_choices=False)  # type: ignore[return-value]
        except cantools.database.DecodeError as exc:
            raise ProtocolError(f"frame 0x{msg.arbitration_id:03X} ({message.name}): {exc}") from exc
