"""A complete status image -> :class:`~handio.types.HandState`: the decoding half of the host driver.

Positions come from the raw 12-bit channels through the hand's piecewise-linear calibration;
velocities are a low-pass filtered difference over the hand's sampling instants (the cycle
counters the images echo, so a skipped cycle does not halve the velocity); efforts are the
rotating motor torques (a coupled J0's on both J1 and J2, as Shadow's transmission does).

BioTac taring: each fingertip's no-contact baseline is the mean of its first ``tare_samples``
fresh PDC samples (see :class:`backends.biotac.tactile.BiotacContact`); until then the tip reads
level 0 and the state's flags hold ``"<tip>:taring"``.

Not thread-safe by itself: the driver calls it under its lock.
"""

from __future__ import annotations

import numpy as np

from backends.biotac.palm import TYPE_PDC, VALID_OTHER0, PalmTipAssembler, PalmWords
from backends.biotac.spi import BiotacValues
from backends.biotac.tactile import BiotacContact
from backends.shadow_can.calibration import JointCalibration
from backends.shadow_can.link import _INFO_FLAGS
from backends.shadow_can.protocol import ProtocolConfig, flag_names
from handio.spec import HandSpec
from handio.types import HandState, TactileReading


class StatusDecoder:
    """Turns the merged signals of complete status images into hand states, keeping what the
    hand reports only now and then (the rotating motor words, the BioTac words).

    Args:
        spec: the hand.
        protocol: the wiring (motor map, sensor channels, tactile tips).
        calibration: the joint tables.
        rate_hz: host cycle rate, Hz (converts echoed cycle counts to seconds).
        velocity_tau: time constant of the velocity low-pass, s.
        tare_samples: fresh PDC samples averaged into each tip's baseline.
    """

    def __init__(
        self,
        spec: HandSpec,
        protocol: ProtocolConfig,
        calibration: JointCalibration,
        rate_hz: float,
        velocity_tau: float,
        tare_samples: int,
    ) -> None:
        self.spec = spec
        self.calibration = calibration
        self.rate_hz = rate_hz
        self.velocity_tau = velocity_tau
        self.slot_actuator = np.array([spec.actuator_index(n) for n in protocol.motor_map])
        """Actuator index of each motor slot (Motor00..Motor19)."""
        self._channel_joint = np.array([spec.joint_index(n) for n in protocol.sensor_channels])
        self._joint_actuator = np.zeros(spec.n_joints, dtype=int)
        for a, act in enumerate(spec.actuators):
            for j in act.joints:
                self._joint_actuator[spec.joint_index(j)] = a
        self._tips = protocol.tactile_tips
        self._tip_finger = {t: t for t in self._tips if t in spec.finger_names}
        self.assemblers = {t: PalmTipAssembler(protocol.tactile_electrodes) for t in self._tips}
        self.contacts = {t: BiotacContact(tare_samples) for t in self._tips}
        self._raw = np.zeros(24)
        self._efforts = np.zeros(spec.n_actuators)
        self._motor_flags = np.zeros(20, dtype=np.int64)
        self._halted = 0
        self._halted_prev = 0
        self._prev: tuple[int, np.ndarray] | None = None
        self._velocity = np.zeros(spec.n_joints)
        self._tactile: dict[str, TactileReading] = {}
        self.halts = 0
        """Motors that halted while the host wanted them running (the watchdog's), in the window."""
        self.flags_seen: dict[str, set[str]] = {}
        """Actuator name -> fault flag names reported in the window."""

    def reset_window(self) -> None:
        """Start a new health window (halts and flags seen)."""
        self.halts = 0
        self.flags_seen = {}

    @property
    def tared(self) -> bool:
        """True once every fingertip has its no-contact baseline."""
        return all(c.tared for c in self.contacts.values())

    def taring(self) -> str:
        """The tips still taring, each with the samples it has (``"th 3/23, ff 2/23"``)."""
        return ", ".join(f"{t} {c.tare_count}/{c.tare_samples}" for t, c in self.contacts.items() if not c.tared)

    def tare(self) -> None:
        """Re-tare every tip from the next fresh samples."""
        for contact in self.contacts.values():
            contact.tare()

    def biotac(self) -> dict[str, BiotacValues]:
        """Newest reassembled BioTac values per tip."""
        return {t: a.values() for t, a in self.assemblers.items()}

    def build(self, echo: int, time: float, s: dict[str, float], wanted: bool) -> HandState:
        """The hand state of one complete status image.

        Args:
            echo: the cycle counter the image echoes.
            time: the state's time, s (the command's send time on the hand's clock).
            s: the image's signals, merged over its frames.
            wanted: the host is demanding motion now (a motor halting then is a watchdog halt).
        """
        for c in range(24):
            key = f"JointRaw{c:02d}"
            if key in s:
                self._raw[c] = s[key]
        positions = np.empty(self.spec.n_joints)
        positions[self._channel_joint] = self.calibration.to_rad(self._raw)
        if self._prev is not None:
            cycles = (echo - self._prev[0]) & 0xFFFF
            dt = cycles / self.rate_hz
            if dt > 0:
                alpha = 1.0 - np.exp(-dt / self.velocity_tau)
                self._velocity += alpha * ((positions - self._prev[1]) / dt - self._velocity)
        self._prev = (echo, positions)
        names = self.spec.actuator_names
        if "MotorId" in s and 0 <= int(s["MotorId"]) < 20:
            m = int(s["MotorId"])
            self._motor_flags[m] = int(s["MotorFlags"])
            self._efforts[self.slot_actuator[m]] = s["MotorTorque"]
            faults = set(flag_names(self._motor_flags[m])) - _INFO_FLAGS
            if faults:
                self.flags_seen.setdefault(names[self.slot_actuator[m]], set()).update(faults)
        self._halted = int(s["HaltedMask"])
        risen = self._halted & ~self._halted_prev
        self._halted_prev = self._halted
        if risen and wanted:
            # A motor stopped while the host wanted it running: its watchdog (no demand for
            # 20 ms), unless a fault flag holds it off (that one is in motor_flags).
            for m in range(20):
                if risen >> m & 1 and not set(flag_names(int(self._motor_flags[m]))) - _INFO_FLAGS:
                    self.halts += 1
        self._feed_tactile(s)
        tactile = {f: self._tactile.get(f, TactileReading(level=0, pressure=0.0)) for f in self._tip_finger}
        flags = [f"{tip}:taring" for tip, contact in self.contacts.items() if not contact.tared]
        for m in range(20):
            actuator = names[self.slot_actuator[m]]
            flags += [f"{actuator}:{n}" for n in flag_names(int(self._motor_flags[m]))]
            if self._halted >> m & 1:
                flags.append(f"{actuator}:halted")
        return HandState(
            time=time,
            positions=positions,
            velocities=self._velocity.copy(),
            efforts=self._efforts[self._joint_actuator].copy(),
            tactile=tactile,
            flags=tuple(flags),
        )

    def _feed_tactile(self, s: dict[str, float]) -> None:
        for tip in self._tips:
            if f"{tip}_Valid" not in s:
                continue
            assembler = self.assemblers[tip]
            words = PalmWords(
                int(s[f"{tip}_Type"]),
                int(s[f"{tip}_Valid"]),
                int(s[f"{tip}_Pac0"]),
                int(s[f"{tip}_Pac1"]),
                int(s[f"{tip}_Other0"]),
                int(s[f"{tip}_Other1"]),
            )
            assembler.feed(words)
            if assembler.complete:
                fresh = words.tactile_type == TYPE_PDC and bool(words.valid & VALID_OTHER0)
                reading = self.contacts[tip].update(assembler.values(), fresh=fresh)
                if tip in self._tip_finger:
                    self._tactile[self._tip_finger[tip]] = reading
