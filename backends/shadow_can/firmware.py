"""The virtual hand: an emulator of the Shadow palm and motor firmware on a CAN bus.

:class:`HandFirmware` is the pure part: it takes frames and the time on the hand's clock and
returns the frames to send, so tests drive it with exact times. :class:`VirtualHand` runs it on a
real python-can bus in a thread (``handio virtual-hand`` runs one as its own process).

What it does, as the protocol says (``configs/protocols/shadow_hand.dbc``):

* Latches ``Targets`` frames; on the command image's closing frame (``Sync`` / ``CommandFD``) it
  applies them as the demand of the motors they address, advances its plant to now, and answers
  with the status image, ``CycleStatus``/``StatusFD`` last, echoing the cycle counter.
* Motor watchdog: a motor without a demand for 20 ms on the hand's clock halts and raises
  ``NO_DEMAND`` (0x0400); a new demand releases it. Serious flags (injected H-bridge fault,
  over-temperature above 60 degC, EEPROM CRC) switch the motor off until the fault is cleared.
* Plants: first-order joint dynamics towards the targets within the joint limits (a coupled J0
  target split evenly over J1 and J2, as Shadow's simulated transmission does), or a MuJoCo hand.
* Motor control rate (``control_hz``, 1 kHz by default): the plant is stepped at that rate
  towards setpoints that ramp from one host demand to the next over the host's period
  (:class:`~backends.shadow_can.plants.DemandRamp`), so a host slower than the firmware (or one
  that skipped a slot) moves the joints without a step at every host cycle.
* Joint sensors: the plant's angles through the hand's inverted calibration tables, plus one
  count of noise. Tactile: a BioTac model per fingertip driven by the plant's tip forces, as the
  palm sends it (PAC pair and the requested rotating pair).
* Faults (:class:`Faults`): drop a fraction of frames in each direction, delay answers, stop
  answering, raise motor flags.
* Object placement (``place_after``): on the real hand the operator starts the driver with the
  fingertips free, so that the BioTacs tare at no contact, and then places the object in the
  hand (thesis Chapter 7). The firmware emulates that: until ``place_after`` seconds after the
  host's first command image, the scene stands still in its start pose with the object not yet
  in the hand. Every BioTac reads its resting values (no force) and the plant is not advanced,
  because a MuJoCo scene cannot move its fingers without the object they grasp; targets the
  host sends meanwhile are latched, and the plant starts from its start pose towards them at
  placement. Joint readings are the start pose's until then; motor flags, the watchdog and
  heartbeats run as always.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import can
import numpy as np

from backends.biotac.model import BiotacBank, BiotacModel
from backends.biotac.palm import pair_columns
from backends.shadow_can.calibration import JointCalibration
from backends.shadow_can.plants import DemandRamp, FirstOrderPlant, Plant
from backends.shadow_can.plants import MujocoPlant as MujocoPlant  # re-exported: it lived here
from backends.shadow_can.protocol import (
    SERIOUS_FLAGS,
    Demand,
    MotorFlag,
    ProtocolConfig,
    ShadowCanCodec,
    load_protocol,
)
from handio.errors import ConfigError, ProtocolError
from handio.spec import HandSpec, load_hand_spec

WATCHDOG_S = 0.020
"""No demand for this long halts a motor (Shadow's motor firmware)."""
HEARTBEAT_S = 0.100
OVER_TEMPERATURE_C = 60.0
FIRMWARE_REVISION = 0x0230
PALM = 255
"""``ReqMotor``/``SlowMotor`` value addressing the palm itself."""


class SlowId:
    """Slow-data ids (``SlowDataRequest.ReqSlowId``): Shadow's SLOW_MISC ones, plus the palm's."""

    FIRMWARE_REVISION = 1
    SERIAL = 4
    GEAR_RATIO = 6
    YEAR = 7
    DATE = 8
    """Month and day of manufacture, MMDD."""
    CONTROL_FREQUENCY = 15
    TEMPERATURE = 32
    VOLTAGE = 33
    DEMANDS_OUTSIDE_LIMITS = 64
    """Palm only: position targets received outside the joint limits (clamped by the hand)."""
    FRAMES_RECEIVED = 65
    FRAMES_DROPPED = 66
    """Palm only: frames the drop fault threw away, both directions."""
    CYCLES_ANSWERED = 67


@dataclass
class Faults:
    """Faults to inject; change them while the hand runs.

    Attributes:
        drop: fraction (0..1) of frames lost in each direction, independently per frame.
        delay: seconds between a command image's close and the status image going out.
        silent: answer nothing at all (no status images, no heartbeats): a dead hand.
        flags: motor index -> FLAGS bits to raise (a serious one switches the motor off).
    """

    drop: float = 0.0
    delay: float = 0.0
    silent: bool = False
    flags: dict[int, int] = field(default_factory=dict)


@dataclass
class FirmwareStats:
    """Counters the palm keeps (and reports as slow data)."""

    frames_received: int = 0
    frames_dropped: int = 0
    cycles_answered: int = 0
    demands_outside_limits: int = 0
    missed_targets: int = 0
    undecodable: int = 0
    overruns: int = 0
    """Command images skipped because a newer one was already waiting."""


class HandFirmware:
    """The palm and its 20 motor boards, emulated frame by frame (no bus, no threads).

    Args:
        spec: the hand (limits, actuators).
        plant: what moves (default: :class:`FirstOrderPlant`).
        protocol: bus configurations and wiring (default: shipped ``shadow_can.yaml``).
        bus: bus configuration name (default: the protocol's default).
        calibration: the hand's joint tables (default: the spec's name).
        faults: what to inject.
        seed: seed of noise, tactile models and frame drops.
        place_after: seconds after the host's first command image at which the object is placed
            in the hand (module docstring); None: it is there from boot. Meant for a plant
            that holds an object (:class:`MujocoPlant`).
        control_hz: the motor firmware's control rate, Hz: the plant is stepped at this rate
            towards setpoints that ramp from one host demand to the next
            (:class:`~backends.shadow_can.plants.DemandRamp`), so motion has no step at each
            host cycle. None: no interpolation, the plant moves straight towards the newest
            demand from the instant it came.

    Raises:
        ConfigError: a negative ``place_after``.
    """

    def __init__(
        self,
        spec: HandSpec | None = None,
        plant: Plant | None = None,
        *,
        protocol: ProtocolConfig | None = None,
        bus: str | None = None,
        calibration: JointCalibration | None = None,
        faults: Faults | None = None,
        seed: int = 0,
        place_after: float | None = None,
        control_hz: float | None = 1000.0,
    ) -> None:
        if place_after is not None and not place_after >= 0:
            raise ConfigError(f"place_after={place_after!r}: must be >= 0 s (or None: placed from boot)")
        if control_hz is not None and not 0 < control_hz < float("inf"):
            raise ConfigError(f"control_hz={control_hz!r}: must be a positive rate in Hz (or None: no interpolation)")
        self.control_period = None if control_hz is None else 1.0 / control_hz
        self.place_after = place_after
        self.placed_at: float | None = None
        """Hand-clock time the object is placed, s: set at the host's first command image
        (None before it, and always when ``place_after`` is None)."""
        self.spec = spec or load_hand_spec()
        self.protocol = protocol or load_protocol()
        self.codec = ShadowCanCodec(self.protocol.bus(bus))
        self.plant: Plant = plant or FirstOrderPlant(self.spec)
        self.calibration = calibration or JointCalibration.load(self.spec.name, self.protocol.sensor_channels)
        self.faults = faults or Faults()
        self.rng = np.random.default_rng(seed)
        self.stats = FirmwareStats()
        self._slot_actuator = np.array([self.spec.actuator_index(n) for n in self.protocol.motor_map])
        self._channel_joint = np.array([self.spec.joint_index(n) for n in self.protocol.sensor_channels])
        self._biotac = {
            tip: BiotacModel(self.rng, self.protocol.tactile_electrodes) for tip in self.protocol.tactile_tips
        }
        # All tips sampled in one go (same values as one model after another, see BiotacBank):
        # the per-tip Python loop was most of the emulator's time per cycle.
        self._tips = tuple(self._biotac)
        self._bank = BiotacBank(list(self._biotac.values()))
        self._joint_keys = tuple(f"JointRaw{c:02d}" for c in range(24))
        self._tip_keys = tuple(
            tuple(f"{tip}_{k}" for k in ("Type", "Valid", "Pac0", "Pac1", "Other0", "Other1")) for tip in self._tips
        )
        n = self.spec.n_actuators
        self.ramp = DemandRamp(self.spec.actuator_positions(self.plant.positions()), WATCHDOG_S)
        self._advanced_to: float | None = None
        self.last_demand = np.zeros(n)
        """Hand-clock time of each motor's last demand, s (boot time until the first)."""
        self.halted_at = np.full(n, np.nan)
        """Hand-clock time each motor was last halted by its watchdog, s (NaN: running)."""
        self.flags = np.zeros(n, dtype=np.int64)
        self.temperature = np.full(n, 31.5)
        self._latched: dict[int, dict[str, float]] = {}
        self._start: float | None = None
        self._next_beat = 0.0
        self._cycle = 0

    def placed(self, now: float) -> bool:
        """True when the object is in the hand at hand-clock time ``now``, s."""
        if self.place_after is None:
            return True
        return self.placed_at is not None and now >= self.placed_at

    @property
    def goals(self) -> np.ndarray:
        """The newest demand per actuator, rad (the setpoints ramp towards it)."""
        return self.ramp.goals

    def _advance(self, now: float) -> None:
        """Move the plant to ``now``: in control periods while a setpoint ramps, then at once."""
        if not self.placed(now):
            return
        enabled = self.enabled()
        t = self._advanced_to
        if self.control_period is not None and t is not None:
            end = min(now, self.ramp.ramp_end())
            # The half period of slack keeps float round-off from adding a sliver of a step.
            while t + 1.5 * self.control_period <= end:
                t += self.control_period
                self.plant.advance(t, self.ramp.setpoint(t), enabled)
        self.plant.advance(now, self.ramp.setpoint(now), enabled)
        self._advanced_to = max(now, t or now)

    # -- motors ----------------------------------------------------------------------------
    def motor_flags(self) -> np.ndarray:
        """Every motor slot's FLAGS word now (slot order)."""
        flags = self.flags[self._slot_actuator].copy()
        for m, bits in self.faults.flags.items():
            flags[m] |= bits
        hot = self.temperature[self._slot_actuator] > OVER_TEMPERATURE_C
        flags[hot] |= int(MotorFlag.OVER_TEMPERATURE)
        return flags

    def enabled(self) -> np.ndarray:
        """Per actuator (spec order): True while no serious flag holds it off."""
        on = np.ones(self.spec.n_actuators, dtype=bool)
        on[self._slot_actuator] = (self.motor_flags() & int(SERIOUS_FLAGS)) == 0
        return on

    def halted_mask(self) -> int:
        """Bit per motor slot that a serious flag holds off."""
        off = np.flatnonzero(self.motor_flags() & int(SERIOUS_FLAGS))
        return int(np.sum(1 << off)) if off.size else 0

    def _watchdog(self, now: float) -> None:
        """Halt every motor whose 20 ms ran out by ``now``, at the instant it ran out.

        The plant is first advanced to each expiry with the motor still on, so a late call
        (the emulator's thread woke up late) changes nothing: on the hand's clock the motor
        stops exactly 20 ms after its last demand, as the firmware's timer would stop it.
        """
        running = ~(self.flags & int(MotorFlag.NO_DEMAND)).astype(bool)
        due = self.last_demand + WATCHDOG_S
        expired = running & (due <= now)
        if not expired.any():
            return  # the common case, once per received frame: no np.unique
        for t in np.unique(due[expired]):
            self._advance(float(t))
            hit = expired & (due == t)
            self.flags[hit] |= int(MotorFlag.NO_DEMAND)
            self.halted_at[hit] = t

    def next_deadline(self) -> float:
        """The earliest hand-clock time at which something is due (a watchdog or a heartbeat)."""
        running = ~(self.flags & int(MotorFlag.NO_DEMAND)).astype(bool)
        due = self.last_demand[running] + WATCHDOG_S
        return min([self._next_beat, *due.tolist()])

    # -- frames ----------------------------------------------------------------------------
    def _lost(self) -> bool:
        if self.faults.drop and self.rng.random() < self.faults.drop:
            self.stats.frames_dropped += 1
            return True
        return False

    def tick(self, now: float) -> list[can.Message]:
        """Run the timers at hand-clock time ``now``, s: watchdogs, then the heartbeat if due."""
        if self._start is None:
            # Boot: the watchdogs start counting now, so motors never demanded halt 20 ms later.
            self._start = now
            self._next_beat = now
            self.last_demand[:] = now
        self._watchdog(now)
        out: list[can.Message] = []
        if now >= self._next_beat:
            self._next_beat = now + HEARTBEAT_S
            if not self.faults.silent and not self._lost():
                halted = bin(self.halted_mask()).count("1")
                out.append(
                    self.codec.encode(
                        self.codec.message("Heartbeat"),
                        {
                            "HandState": 4 if halted == 20 else 5,
                            "UptimeMs": int((now - self._start) * 1000) & 0xFFFFFFFF,
                            "HaltedCount": halted,
                            "FirmwareRev": FIRMWARE_REVISION,
                        },
                    )
                )
        return out

    def on_frame(self, msg: can.Message, now: float) -> list[can.Message]:
        """Take one received frame at hand-clock time ``now``, s; return the frames to send."""
        out = self.tick(now)
        if self._lost():
            return out
        self.stats.frames_received += 1
        if msg.arbitration_id not in self.codec.host_ids and msg.arbitration_id != 0x600:
            return out  # another node's frame (or our own echo): not addressed to the palm
        try:
            message, signals = self.codec.decode(msg)
        except ProtocolError:
            self.stats.undecodable += 1
            return out
        if message.name == "SlowDataRequest":
            return out + self._slow_data(int(signals["ReqMotor"]), int(signals["ReqSlowId"]))
        self._latched[msg.arbitration_id] = signals
        if msg.arbitration_id == self.codec.command_close_id:
            status = self._cycle_close(signals, now)
            if not self.faults.silent:
                out += [f for f in status if not self._lost()]
        return out

    def _cycle_close(self, close: dict[str, float], now: float) -> list[can.Message]:
        if self.place_after is not None and self.placed_at is None:
            self.placed_at = now + self.place_after
        cycle = int(close["Cycle"])
        demand = int(close["Demand"]) == Demand.POSITION
        missed = 0
        if self.control_period is not None:
            # The setpoints ramped until now along the previous demands: move there first.
            self._watchdog(now)
            self._advance(now)
        if demand:
            for frame_id in self.codec.host_ids:
                signals = self._latched.get(frame_id)
                if signals is None:
                    missed += 1 if frame_id in self.codec.target_ids else 0
                    continue
                self._apply_targets(signals, now)
        self._latched.clear()
        self.stats.missed_targets += missed
        self._watchdog(now)
        self._advance(now)
        self.stats.cycles_answered += 1
        self._cycle = cycle
        return self.codec.encode_status(
            cycle, self._status_signals(cycle, int(close["TactileType"]), missed, now), strict=False
        )

    def _apply_targets(self, signals: dict[str, float], now: float) -> None:
        slots = [int(name[5:]) for name in signals if name.startswith("Motor")]
        if not slots:
            return
        a = self._slot_actuator[slots]
        value = np.array([signals[f"Motor{m:02d}"] for m in slots])
        lower, upper = self.spec.actuator_lower[a], self.spec.actuator_upper[a]
        # One count of the 1e-4 rad encoding of slack: a target the host clamped exactly to a
        # limit may round past it by half a count.
        self.stats.demands_outside_limits += int(np.sum((value < lower - 1e-4) | (value > upper + 1e-4)))
        goals = np.clip(value, lower, upper)
        if self.control_period is None:
            self.ramp.demand(a, goals, now, np.full(a.size, now))  # no ramp: the goal at once
        else:
            self.ramp.demand(a, goals, now, self.last_demand[a])
        self.last_demand[a] = now
        released = (self.flags[a] & MotorFlag.NO_DEMAND).astype(bool)
        self.flags[a[released]] &= ~int(MotorFlag.NO_DEMAND)
        self.halted_at[a[released]] = np.nan

    def _status_signals(self, cycle: int, tactile_type: int, missed: int, now: float) -> dict[str, float]:
        q = self.plant.positions()
        raw = self.calibration.to_raw(q[self._channel_joint]) + self.rng.integers(-1, 2, size=24)
        signals: dict[str, float] = dict(zip(self._joint_keys, np.clip(raw, 0, 4095).astype(int).tolist()))
        forces = self.plant.tip_forces() if self.placed(now) else {}
        pac, channels = self._bank.sample(np.array([forces.get(tip, 0.0) for tip in self._tips], dtype=float))
        valid, columns = pair_columns(tactile_type, self._bank.electrodes)
        others = [channels[:, c].tolist() if c is not None else [0] * len(self._tips) for c in columns]
        pacs = pac.tolist()
        for i, keys in enumerate(self._tip_keys):
            signals.update(zip(keys, (tactile_type, valid, pacs[i][0], pacs[i][1], others[0][i], others[1][i])))
        motor = cycle % 20
        a = self._slot_actuator[motor]
        age = (now - float(np.max(self.last_demand))) * 1000.0
        signals.update(
            {
                "MotorId": motor,
                "MotorFlags": int(self.motor_flags()[motor]),
                "MotorTorque": int(self.plant.efforts()[a]),
                "MotorTemperature": round(float(self.temperature[a]) * 256) / 256,
                "HaltedMask": self.halted_mask(),
                "DemandAge": int(min(age, 255)),
                "TipsPresent": 0x1F,
                "MissedTargets": missed,
            }
        )
        return signals

    def _slow_data(self, motor: int, slow_id: int) -> list[can.Message]:
        value, status = 0, 0
        palm = {
            SlowId.FIRMWARE_REVISION: FIRMWARE_REVISION,
            SlowId.DEMANDS_OUTSIDE_LIMITS: self.stats.demands_outside_limits,
            SlowId.FRAMES_RECEIVED: self.stats.frames_received,
            SlowId.FRAMES_DROPPED: self.stats.frames_dropped,
            SlowId.CYCLES_ANSWERED: self.stats.cycles_answered,
        }
        if motor == PALM:
            value, status = (palm[slow_id], 0) if slow_id in palm else (0, 1)
        elif 0 <= motor < 20:
            a = self._slot_actuator[motor]
            items = {
                SlowId.FIRMWARE_REVISION: 0x0103,
                SlowId.SERIAL: 1000 + motor,
                SlowId.GEAR_RATIO: (131 << 8) | 128,
                SlowId.YEAR: 2024,
                SlowId.DATE: 612,
                SlowId.CONTROL_FREQUENCY: 5000,
                SlowId.TEMPERATURE: int(self.temperature[a] * 256),
                SlowId.VOLTAGE: int(24.0 * 256),
            }
            value, status = (items[slow_id], 0) if slow_id in items else (0, 1)
        else:
            status = 2
        if self.faults.silent or self._lost():
            return []
        return [
            self.codec.encode(
                self.codec.message("SlowData"),
                {
                    "SlowMotor": motor,
                    "SlowId": slow_id,
                    "SlowValue": value,
                    "SlowStatus": status,
                },
            )
        ]

    def overheat(self, motor: int, celsius: float = 65.0) -> None:
        """Set motor slot ``motor``'s temperature, degC (above 60 it halts with 0x8000)."""
        self.temperature[self._slot_actuator[motor]] = celsius
