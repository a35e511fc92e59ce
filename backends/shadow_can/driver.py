"""The host driver: :class:`ShadowCanHand`, a :class:`~handio.interface.HandInterface` on any
python-can bus.

Two threads, as a real-time EtherCAT master and python-can's ``Notifier`` split the work:

* the **cycle thread** sends one command image per period on absolute deadlines
  (``perf_counter_ns``, so a late cycle does not shift the ones after it): the newest safe
  targets (or no demand before the first command and after :meth:`_go_limp`), the cycle
  counter, and the BioTac request type of the rotation;
* the **reader thread** decodes every frame through the DBC and assembles the hand's status
  image; the frame that echoes the counter closes it. A cycle whose complete image did not come
  back within ``answer_timeout`` is a lost cycle.

When nothing came back for ``answer_timeout`` the link counts as lost: reads raise
:class:`~handio.errors.DeviceTimeout` saying for how long, the host stops demanding motion (as
Shadow's EtherCAT loop halts the motors on a communication error) until the next
:meth:`command`, and :attr:`ShadowCanHand.link` and :attr:`ShadowCanHand.last_state` say so.

BioTac taring: each fingertip's no-contact baseline is the mean of its first ``tare_samples``
fresh PDC samples after open (or after :meth:`ShadowCanHand.tare`). The palm sends PDC once per
rotation of the tactile request types (11 cycles for 19 electrodes), so a tare takes
``(tare_samples + 1) * 11 / rate_hz`` seconds after the first status image, the extra rotation
filling in every channel: 1.06 s at the classic bus's 250 Hz with the default 23 samples,
0.26 s at CAN FD's 1 kHz. Until then the tip reads level 0 and ``HandState.flags`` holds
``"<tip>:taring"``; :meth:`ShadowCanHand.wait_tared` blocks until every tip is tared. Start the
driver with the fingertips free and place the object after that, as an operator does.

Positions come from the raw 12-bit channels through the hand's piecewise-linear calibration;
velocities are a low-pass filtered difference over the hand's sampling instants; efforts are the
rotating motor torques (a coupled J0's on both J1 and J2, as Shadow's transmission does).
"""

from __future__ import annotations

import logging
import socket
import threading
import time
from collections import OrderedDict, deque
from collections.abc import Callable, Mapping
from dataclasses import replace

import can
import numpy as np
from can.interfaces.socketcand.socketcand import convert_can_message_to_ascii_message

from backends.biotac.palm import TYPE_PDC, VALID_OTHER0, PalmTipAssembler, PalmWords, rotation
from backends.biotac.spi import BiotacValues
from backends.biotac.tactile import BiotacContact
from backends.shadow_can.calibration import JointCalibration
from backends.shadow_can.link import (
    _BUS_OPTIONS,
    _CAN_ERR_BUSOFF,
    _INFO_FLAGS,
    LinkStatus,
    ShadowCanOptions,
    _fatal_cause,
)
from backends.shadow_can.protocol import (
    CLASSIC_ONLY,
    BusConfig,
    ProtocolConfig,
    ShadowCanCodec,
    flag_names,
    load_protocol,
)
from handio.clock import WallClock
from handio.errors import (
    ConfigError,
    DeviceTimeout,
    HandInitializationError,
    HandOperationError,
    ProtocolError,
)
from handio.health import LinkHealth
from handio.interface import HandInterface
from handio.registry import BackendURL, check_options
from handio.safety import SafetyConfig
from handio.spec import HandSpec, load_hand_spec
from handio.types import HandState, TactileReading

_log = logging.getLogger(__name__)


class ShadowCanHand(HandInterface):
    """A Shadow hand speaking handio's CAN protocol, on any python-can bus.

    Args:
        bus: an open python-can bus to use (the hand shuts it down on close); default: opened
            from ``interface``, ``channel`` and ``bus_options``.
        interface: python-can interface name (``virtual``, ``socketcan``, ``socketcand``, ...).
        channel: python-can channel (``hand0``, ``can0``, ...).
        bus_config: bus configuration name in ``shadow_can.yaml`` (``classic`` or ``fd``);
            default the protocol's default (``classic`` on interfaces without CAN FD).
        rate_hz: host cycle rate, Hz (default: the configuration's).
        spec: the hand (default ``shadow_e_right``).
        calibration: joint tables (default: the spec's, ``configs/hands/calibration``).
        protocol: bus configurations and wiring (default: the shipped file).
        safety: safety filter settings.
        answer_timeout: seconds without a complete status image before a cycle counts as lost
            and, with nothing at all, the link as lost.
        velocity_tau: time constant of the velocity low-pass, s.
        tare_samples: fresh PDC samples per tip averaged into its no-contact baseline (one per
            rotation of the tactile types: the default takes about 1 s at 250 Hz).
        bus_options: extra ``can.Bus`` keyword arguments (``host``, ``port``, ``tcp_tune``...).
        connect_timeout: seconds to wait for the first complete status image at open.

    Raises:
        ConfigError: a bad option (the message names it), e.g. CAN FD on socketcand.
        HandInitializationError: the bus could not be opened, or the hand did not answer
            within ``connect_timeout``.
    """

    def __init__(
        self,
        bus: can.BusABC | None = None,
        *,
        interface: str = "virtual",
        channel: str = "hand0",
        bus_config: str | None = None,
        rate_hz: float | None = None,
        spec: HandSpec | None = None,
        calibration: JointCalibration | None = None,
        protocol: ProtocolConfig | None = None,
        safety: SafetyConfig | None = None,
        answer_timeout: float = 0.05,
        velocity_tau: float = 0.02,
        tare_samples: int = 23,
        bus_options: Mapping[str, object] | None = None,
        connect_timeout: float = 2.0,
    ) -> None:
        spec = spec or load_hand_spec()
        super().__init__(spec, WallClock(), safety)
        self.protocol = protocol or load_protocol()
        if bus_config is None and interface in CLASSIC_ONLY and bus is None:
            bus_config = "classic"
        self.bus_config: BusConfig = self.protocol.bus(bus_config)
        if self.bus_config.fd and interface in CLASSIC_ONLY and bus is None:
            raise ConfigError(
                f"bus={bus_config!r} uses CAN FD frames, which interface={interface!r} cannot carry; use bus=classic"
            )
        # The same bounds as the URL's: an infinite rate is a busy loop, a tiny one never cycles.
        checked = check_options(
            ShadowCanOptions,
            {"rate": rate_hz or self.bus_config.rate_hz, "answer_timeout": answer_timeout},
            "ShadowCanHand",
        )
        self.rate_hz = float(checked.rate or self.bus_config.rate_hz)
        self.answer_timeout = answer_timeout
        self.velocity_tau = velocity_tau
        self.codec = ShadowCanCodec(self.bus_config)
        self.calibration = calibration or JointCalibration.load(spec.name, self.protocol.sensor_channels)
        self._slot_actuator = np.array([spec.actuator_index(n) for n in self.protocol.motor_map])
        self._channel_joint = np.array([spec.joint_index(n) for n in self.protocol.sensor_channels])
        self._joint_actuator = np.zeros(spec.n_joints, dtype=int)
        for a, act in enumerate(spec.actuators):
            for j in act.joints:
                self._joint_actuator[spec.joint_index(j)] = a
        self._rotation = rotation(self.protocol.tactile_electrodes)
        self._tips = self.protocol.tactile_tips
        self._tip_finger = {t: t for t in self._tips if t in spec.finger_names}
        self._assembler = {t: PalmTipAssembler(self.protocol.tactile_electrodes) for t in self._tips}
        self._contact = {t: BiotacContact(tare_samples) for t in self._tips}

        self._cv = threading.Condition()
        self._targets: dict[str, float] | None = None
        self._demand = False
        self._cycle = 0
        self._inflight: OrderedDict[int, float] = OrderedDict()
        self._pending: dict[int, dict[str, float]] = {}
        self._raw = np.zeros(24)
        self._efforts = np.zeros(spec.n_actuators)
        self._motor_flags = np.zeros(20, dtype=np.int64)
        self._halted = 0
        self._state: HandState | None = None
        self._state_rx = -np.inf
        self._prev: tuple[int, np.ndarray] | None = None
        self._velocity = np.zeros(spec.n_joints)
        self._tactile: dict[str, TactileReading] = {}
        self._slow: deque[dict[str, float]] = deque(maxlen=16)
        self._heartbeat_state: int | None = None
        self._counts = dict.fromkeys(
            (
                "sent",
                "complete",
                "lost",
                "lost_frames",
                "late",
                "late_answered",
                "hand_missed",
                "bus",
                "protocol",
                "timeouts",
                "deferred",
            ),
            0,
        )
        self._comm_lost = False
        # Link health (handio.health.LinkHealth): causes, late answers, halts, flags.
        self._fatal: str | None = None
        self._overdue: OrderedDict[int, float] = OrderedDict()
        self._last_frame_rx = -np.inf
        self._late_rx = -np.inf
        self._late_delay = 0.0
        self._busoff_rx = -np.inf
        self._wanted = False
        self._halted_prev = 0
        self._window: dict[str, float] = {}
        self._window_counts = dict(self._counts)
        self._flags_seen: dict[str, set[str]] = {}
        self.last_exception: BaseException | None = None
        self.periods: deque[float] = deque(maxlen=20000)
        """Seconds between consecutive cycle starts (the achieved period), newest last."""
        self.round_trips: deque[float] = deque(maxlen=20000)
        """Seconds from a command image's send to its complete status image, newest last."""

        if bus is None:
            kwargs = dict(bus_options or {})
            if interface == "socketcand":
                # Without TCP_NODELAY, Nagle holds each small frame back for the previous
                # one's ACK: most cycles then miss answer_timeout (issue 30).
                kwargs.setdefault("tcp_tune", True)
            if self.bus_config.fd:
                kwargs.setdefault("fd", True)
            try:
                bus = can.Bus(interface=interface, channel=channel, **kwargs)
            except (can.CanError, OSError, ValueError, ImportError, TimeoutError) as exc:
                raise HandInitializationError(
                    f"shadow-can: could not open interface={interface!r} channel={channel!r}: {exc}"
                ) from exc
        self.bus = bus
        # HandState.time is on self.clock; the threads stamp with perf_counter, offset by this.
        self._clock_origin = time.perf_counter() - self.clock.now()
        # The link can only be judged lost once it had a chance to answer.
        self._opened_at = time.perf_counter()
        self._window = {"start": self._opened_at, "longest_gap": 0.0, "max_late": 0.0, "halts": 0}
        self._socket = getattr(bus, "_SocketCanDaemonBus__socket", None)
        """socketcand's TCP socket (python-can hides it): recv() cannot tell its EOF from a timeout."""
        self.sent_observers: list[Callable[[can.Message], None]] = []
        """Called with each frame the host sends around ``bus.send`` (socketcand's one-write images)."""
        self._stop = threading.Event()
        self._reader = threading.Thread(target=self._read_loop, name="ShadowCanHand-reader", daemon=True)
        self._cycler = threading.Thread(target=self._cycle_loop, name="ShadowCanHand-cycle", daemon=True)
        self._reader.start()
        self._cycler.start()
        self._mark_open()
        try:
            self._read_state(connect_timeout)
        except (DeviceTimeout, HandOperationError) as exc:
            with self._cv:
                late, delay = self._counts["late_answered"], self._window["max_late"]
            self.close()
            where = f"the hand on interface={interface!r} channel={channel!r}"
            if late:
                raise HandInitializationError(
                    f"shadow-can: {where} answers late: up to {delay * 1e3:.0f} ms after each command, "
                    f"beyond answer_timeout={answer_timeout} s ({late} late answers in {connect_timeout} s); "
                    "raise answer_timeout or fix the link"
                ) from exc
            raise HandInitializationError(
                f"shadow-can: {where} did not answer within {connect_timeout} s ({exc})"
            ) from exc

    @classmethod
    def from_url(cls, url: BackendURL, **overrides: object) -> ShadowCanHand:
        """``shadow-can://?interface=socketcand&host=127.0.0.1&port=29536&channel=can0&bus=classic``.

        Options: ``interface`` (default ``virtual``), ``channel`` (default ``hand0``), ``bus``
        (``classic``/``fd``), ``rate`` (Hz), ``hand`` (spec name), ``calibration`` (table name),
        ``answer_timeout`` (s), and, passed to ``can.Bus``: ``host``, ``port``, ``tcp_tune``,
        ``bitrate``, ``data_bitrate``, ``receive_own_messages``.

        Raises:
            ConfigError: an unknown option ("did you mean"), or a value of the wrong type or out
                of its bounds (:class:`ShadowCanOptions`).
        """
        parsed = url.options(ShadowCanOptions)
        spec = load_hand_spec(parsed.hand)
        protocol = load_protocol()
        options: dict[str, object] = {
            "interface": parsed.interface,
            "channel": parsed.channel,
            "bus_config": parsed.bus,
            "rate_hz": parsed.rate,
            "spec": spec,
            "calibration": JointCalibration.load(parsed.calibration or spec.name, protocol.sensor_channels),
            "protocol": protocol,
            "answer_timeout": parsed.answer_timeout,
            "bus_options": {k: getattr(parsed, k) for k in _BUS_OPTIONS if k in parsed.model_fields_set},
        }
        options.update(overrides)
        return cls(**options)  # type: ignore[arg-type]

    # -- public extras ---------------------------------------------------------------------
    @property
    def link(self) -> LinkStatus:
        """Counters and the link's health now."""
        with self._cv:
            c = self._counts
            return LinkStatus(
                cycles_sent=c["sent"],
                cycles_complete=c["complete"],
                lost_cycles=c["lost"],
                lost_frames=c["lost_frames"],
                late_echoes=c["late"],
                hand_missed_targets=c["hand_missed"],
                bus_errors=c["bus"],
                protocol_errors=c["protocol"],
                timeouts=c["timeouts"],
                comm_lost=self._comm_lost,
                answer_age=time.perf_counter() - self._state_rx,
                hand_state=self._heartbeat_state,
                deferred_cycles=c["deferred"],
            )

    def link_health(self, reset: bool = False) -> LinkHealth:
        """The link's health since open or the last ``reset=True`` (:class:`handio.health.LinkHealth`).

        Args:
            reset: start a new window after reading this one.
        """
        with self._cv:
            now = time.perf_counter()
            w, c, base = self._window, self._counts, self._window_counts
            late = c["late_answered"] - base["late_answered"]
            gap = now - max(self._state_rx, w["start"])
            health = LinkHealth(
                cycles_sent=c["sent"] - base["sent"],
                late=late,
                lost=c["lost"] - base["lost"] - late,
                longest_gap_s=max(w["longest_gap"], gap),
                watchdog_halts=int(w["halts"]),
                motor_flags={a: tuple(sorted(f)) for a, f in self._flags_seen.items()},
                link_losses=c["timeouts"] - base["timeouts"],
                max_late_s=w["max_late"],
                answer_timeout_s=self.answer_timeout,
                deferred=c["deferred"] - base["deferred"],
                cause=self._cause(now) if self._comm_lost or self._fatal else None,
            )
            if reset:
                self._window = {"start": now, "longest_gap": 0.0, "max_late": 0.0, "halts": 0}
                self._window_counts = dict(c)
                self._flags_seen = {}
        return health

    def _cause(self, now: float) -> str:
        """Why nothing timely comes back (called under the lock)."""
        if self._fatal is not None:
            return self._fatal
        if now - self._busoff_rx <= 2 * self.answer_timeout:
            return "bus-off"
        if now - self._late_rx <= 2 * self.answer_timeout:
            return (
                f"hand answers late: {self._late_delay * 1e3:.0f} ms after the command "
                f"(answer_timeout {self.answer_timeout} s)"
            )
        silent = now - max(self._state_rx, self._opened_at)
        # Frames well after the last status image, and lately: the hand talks but skips cycles.
        if self._last_frame_rx - self._state_rx > self.answer_timeout / 2 and now - self._last_frame_rx < silent / 2:
            return f"hand not answering its cycles for {silent:.3f} s (other frames still arrive)"
        return f"hand silent for {silent:.3f} s"

    @property
    def last_state(self) -> HandState | None:
        """The newest status image received, however old, with the link's counters; its flags
        include ``comm_lost`` while the link is lost. None before the first.
        """
        with self._cv:
            state = self._state
        if state is None:
            return None
        link = self.link
        flags = state.flags + (("comm_lost",) if link.comm_lost else ())
        return replace(state, flags=flags, lost_cycles=link.lost_cycles, errors=link.errors)

    @property
    def tared(self) -> bool:
        """True once every fingertip's BioTac has its no-contact baseline."""
        with self._cv:
            return all(c.tared for c in self._contact.values())

    def tare(self) -> None:
        """Re-tare every fingertip from the next fresh samples (call it with nothing touching)."""
        with self._cv:
            for contact in self._contact.values():
                contact.tare()

    def wait_ready(self, timeout: float = 5.0) -> None:
        """The BioTacs' no-contact baseline is the hand's only warm-up: :meth:`wait_tared`."""
        self.wait_tared(timeout)

    def wait_tared(self, timeout: float = 5.0) -> None:
        """Block until every fingertip's BioTac is tared, so that contact levels mean contact.

        Args:
            timeout: seconds to wait (a tare takes about 1.06 s at 250 Hz, module docstring).

        Raises:
            DeviceTimeout: a tip was still taring after ``timeout`` s; the message names each
                one with the samples it has.
            HandOperationError: the hand is closed.
        """
        self._check_open("wait_tared")
        deadline = time.perf_counter() + timeout
        with self._cv:
            while not all(c.tared for c in self._contact.values()):
                remaining = deadline - time.perf_counter()
                if remaining <= 0:
                    taring = ", ".join(
                        f"{tip} {c.tare_count}/{c.tare_samples}" for tip, c in self._contact.items() if not c.tared
                    )
                    raise DeviceTimeout(
                        f"shadow-can: BioTac tare not complete within timeout={timeout} s (fresh PDC "
                        f"samples: {taring}; one arrives every {len(self._rotation)} answered cycles at "
                        f"{self.rate_hz:g} Hz, {self._counts['lost']} cycles lost)"
                    )
                self._cv.wait(min(remaining, 0.05))

    def read_biotac(self, timeout: float | None = 1.0) -> dict[str, BiotacValues]:
        """Newest BioTac values per fingertip, reassembled from the palm's rotating words.

        Makes the hand a :class:`backends.biotac.BiotacSource`, so
        ``BiotacTactile(hand)`` gives a TactileInterface over the hand's tactile frames.

        Raises:
            DeviceTimeout: no fresh status image within ``timeout`` s.
        """
        self._read_state(timeout)
        with self._cv:
            return {t: a.values() for t, a in self._assembler.items()}

    def slow_data(self, motor: int, slow_id: int, timeout: float = 0.5) -> int:
        """Ask the hand for one slow-data item (``SlowDataRequest``) and wait for the answer.

        Args:
            motor: motor slot 0..19, or 255 for the palm.
            slow_id: item id (``backends.shadow_can.firmware.SlowId``).
            timeout: seconds to wait.

        Raises:
            DeviceTimeout: no answer within ``timeout``.
            ProtocolError: the hand does not know the item or motor.
        """
        self._check_open("slow_data")
        request = self.codec.encode(self.codec.message("SlowDataRequest"), {"ReqMotor": motor, "ReqSlowId": slow_id})
        deadline = time.perf_counter() + timeout
        with self._cv:
            self._slow.clear()
        self._send(request)
        with self._cv:
            while True:
                for answer in self._slow:
                    if int(answer["SlowMotor"]) == motor and int(answer["SlowId"]) == slow_id:
                        if int(answer["SlowStatus"]) != 0:
                            raise ProtocolError(
                                f"slow data motor={motor} id={slow_id}: "
                                f"hand answered status {int(answer['SlowStatus'])}"
                            )
                        return int(answer["SlowValue"])
                remaining = deadline - time.perf_counter()
                if remaining <= 0:
                    raise DeviceTimeout(f"slow data motor={motor} id={slow_id}: no answer within {timeout} s")
                self._cv.wait(remaining)

    # -- HandInterface hooks ---------------------------------------------------------------
    def _read_state(self, timeout: float | None) -> HandState:
        deadline = None if timeout is None else time.perf_counter() + timeout
        with self._cv:
            while True:
                now = time.perf_counter()
                age = now - self._state_rx
                if self._state is not None and age <= self.answer_timeout:
                    link_errors = self._counts["bus"] + self._counts["protocol"] + self._counts["timeouts"]
                    return replace(self._state, lost_cycles=self._counts["lost"], errors=link_errors)
                if self.closed:
                    raise HandOperationError("ShadowCanHand.read() called after close()")
                if self._fatal is not None:
                    raise HandOperationError(
                        f"shadow-can: link lost: {self._fatal} ({self._counts['lost']} cycles lost)"
                    )
                if self._comm_lost and self._state is not None:
                    # Lost once up: an error now (answer_timeout plus at most one cycle after
                    # the last answer), not after the caller's whole timeout.
                    raise DeviceTimeout(
                        f"shadow-can: no answer from the hand: {self._cause(now)} (link lost; last status image "
                        f"{age:.3f} s ago; answer_timeout {self.answer_timeout} s, {self._counts['lost']} cycles lost)"
                    )
                if deadline is not None and now >= deadline:
                    what = "no status image yet" if self._state is None else f"last status image {age:.3f} s ago"
                    raise DeviceTimeout(
                        f"shadow-can: no answer from the hand ({what}; answer_timeout "
                        f"{self.answer_timeout} s, {self._counts['lost']} cycles lost)"
                    )
                wait = self.answer_timeout if deadline is None else min(deadline - now, self.answer_timeout)
                self._cv.wait(max(wait, 1e-4))

    def _write_targets(self, targets: np.ndarray) -> None:
        slots = {f"Motor{m:02d}": float(targets[a]) for m, a in enumerate(self._slot_actuator)}
        with self._cv:
            if self._fatal is not None:
                raise HandOperationError(f"shadow-can: link lost: {self._fatal}; the command was not sent")
            self._targets = slots
            self._demand = self._wanted = True

    def _go_limp(self) -> None:
        # No demand: the motors' own 20 ms watchdog switches them off, as on the real hand.
        with self._cv:
            self._demand = self._wanted = False

    def _close(self) -> None:
        self._stop.set()
        with self._cv:
            self._wanted = False
            self._cv.notify_all()
        for thread in (self._cycler, self._reader):
            if thread.is_alive() and thread is not threading.current_thread():
                thread.join(1.0)
        self.bus.shutdown()

    # -- threads ---------------------------------------------------------------------------
    def _send(self, frame: can.Message) -> None:
        try:
            self.bus.send(frame)
        except (can.CanError, OSError) as exc:
            self._send_failed(exc)

    def _send_failed(self, exc: Exception) -> None:
        """Count a failed send; one that means the link is gone (a reset, a closed server) ends it."""
        cause = _fatal_cause(exc)
        with self._cv:
            self._counts["bus"] += 1
            if cause is not None and not self._stop.is_set():
                self._set_fatal(cause)
        self.last_exception = exc

    def _set_fatal(self, cause: str) -> None:
        """The link is gone for good (called under the lock): stop the threads, wake readers."""
        if self._fatal is None:
            self._fatal = cause
            if not self._comm_lost:
                self._comm_lost = True
                self._counts["timeouts"] += 1
        self._demand = False
        self._cv.notify_all()

    def _cycle_loop(self) -> None:
        period_ns = round(1e9 / self.rate_hz)
        next_ns = time.perf_counter_ns()
        last_start: int | None = None
        while not self._stop.is_set() and self._fatal is None:
            start = time.perf_counter_ns()
            if last_start is not None:
                self.periods.append((start - last_start) / 1e9)
            last_start = start
            self._one_cycle(start / 1e9)
            next_ns += period_ns
            now = time.perf_counter_ns()
            if now > next_ns + 10 * period_ns:
                next_ns = now  # far behind (a stall): restart the grid rather than burst-send
            remaining = (next_ns - time.perf_counter_ns()) / 1e9
            if remaining > 0:
                self._stop.wait(remaining)

    def _one_cycle(self, now: float) -> None:
        with self._cv:
            # Cycles whose echo is overdue are lost.
            while self._inflight:
                oldest, sent_at = next(iter(self._inflight.items()))
                if now - sent_at <= self.answer_timeout:
                    break
                del self._inflight[oldest]
                self._counts["lost"] += 1
                self._overdue[oldest] = sent_at  # an answer may still come, late
                if len(self._overdue) > 1024:
                    self._overdue.popitem(last=False)
            if self._counts["sent"] and now - max(self._state_rx, self._opened_at) > self.answer_timeout:
                if not self._comm_lost:
                    self._comm_lost = True
                    self._counts["timeouts"] += 1
                    self._demand = False  # halt, as Shadow's loop does on a communication error
                    _log.info("shadow-can: link lost: %s", self._cause(now))
                self._cv.notify_all()
            if self._inflight and now - next(reversed(self._inflight.values())) < 1.5 / self.rate_hz:
                # The previous image is still unanswered and only one period old: the hand is
                # behind (a loaded machine, a slow link). A second image now would only make it
                # skip the older one (a palm answers the newest), so this tick is deferred; the
                # next goes out regardless, well inside the motors' 20 ms watchdog.
                self._counts["deferred"] += 1
                return
            cycle = self._cycle = (self._cycle + 1) & 0xFFFF
            targets = self._targets if self._demand else None
            tactile_type = self._rotation[cycle % len(self._rotation)]
            self._inflight[cycle] = now
            self._counts["sent"] += 1
        frames = self.codec.encode_command(cycle, tactile_type, targets)
        if self._socket is not None:
            self._send_image(frames)
        else:
            for frame in frames:
                self._send(frame)

    def _send_image(self, frames: list[can.Message]) -> None:
        """socketcand: the whole command image in one TCP write.

        python-can writes every frame on its own (one segment each with TCP_NODELAY); one write
        costs one system call instead of six and reaches the hand as one piece, so the hand
        sees the image complete at once.
        """
        text = "".join(convert_can_message_to_ascii_message(frame) for frame in frames)
        try:
            assert self._socket is not None
            self._socket.sendall(text.encode("ascii"))
            # These frames went around bus.send: whoever watches what the hand sends (a bus
            # log, handio.canlog) is told here.
            for observer in self.sent_observers:
                for frame in frames:
                    observer(frame)
        except OSError as exc:
            self._send_failed(exc)

    def _read_loop(self) -> None:
        while not self._stop.is_set() and self._fatal is None:
            asked = time.perf_counter()
            try:
                msg = self.bus.recv(0.05)
            except (can.CanError, OSError, ValueError) as exc:
                cause = _fatal_cause(exc)
                with self._cv:
                    self._counts["bus"] += 1
                    if cause is not None and not self._stop.is_set():
                        self._set_fatal(cause)
                self.last_exception = exc
                if cause is not None:
                    return  # nothing more will come: stop rather than spin on the error
                self._stop.wait(0.01)  # a dead interface raises at once: don't spin
                continue
            if msg is not None:
                self._on_frame(msg, time.perf_counter())
            elif time.perf_counter() - asked < 0.025 and (cause := self._socket_closed()) is not None:
                # python-can's socketcand client returns None at once, forever, at EOF.
                with self._cv:
                    if not self._stop.is_set():
                        self._set_fatal(cause)
                return

    def _socket_closed(self) -> str | None:
        """The cause (socketcand only) when the server closed or reset the connection, else None."""
        if self._socket is None:
            return None
        try:
            data = self._socket.recv(1, socket.MSG_PEEK | socket.MSG_DONTWAIT)
        except BlockingIOError:
            return None
        except OSError as exc:
            return _fatal_cause(exc) or (None if self._stop.is_set() else f"server gone: {exc}")
        return "server gone: the server closed the connection" if data == b"" else None

    def _on_frame(self, msg: can.Message, now: float) -> None:
        if msg.is_error_frame:
            with self._cv:
                self._counts["bus"] += 1
                if msg.arbitration_id & _CAN_ERR_BUSOFF:
                    self._busoff_rx = now
            return
        if msg.arbitration_id in self.codec.host_ids or msg.arbitration_id == 0x600:
            return  # another host's command (or our own, looped back)
        try:
            message, signals = self.codec.decode(msg)
        except ProtocolError as exc:
            with self._cv:
                self._counts["protocol"] += 1
            self.last_exception = exc
            return
        with self._cv:
            self._last_frame_rx = now
            if message.name == "Heartbeat":
                self._heartbeat_state = int(signals["HandState"])
            elif message.name == "SlowData":
                self._slow.append(signals)
                self._cv.notify_all()
            elif msg.arbitration_id == self.codec.status_close_id:
                self._close_image(signals, now)
            else:
                self._pending[msg.arbitration_id] = signals

    def _close_image(self, close: dict[str, float], now: float) -> None:
        """Called under the lock with the frame that echoes a cycle."""
        echo = int(close["Echo"])
        seq = echo & 0xF
        frames = [close]
        missing = 0
        for frame_id in self.codec.hand_ids - {self.codec.status_close_id}:
            signals = self._pending.get(frame_id)
            if signals is None or int(signals["Seq"]) != seq:
                missing += 1
            else:
                frames.append(signals)
        self._pending.clear()
        sent_at = self._inflight.pop(echo, None)
        if sent_at is None:
            self._counts["late"] += 1
            overdue = self._overdue.pop(echo, None)
            if overdue is not None and not missing:
                self._counts["late_answered"] += 1
                self._late_rx = now
                self._late_delay = now - overdue
                self._window["max_late"] = max(self._window["max_late"], self._late_delay)
            return
        if missing:
            self._counts["lost"] += 1
            self._counts["lost_frames"] += missing
        else:
            self._counts["complete"] += 1
            self.round_trips.append(now - sent_at)
            w = self._window
            w["longest_gap"] = max(w["longest_gap"], now - max(self._state_rx, w["start"]))
        self._counts["hand_missed"] += int(close["MissedTargets"])
        merged: dict[str, float] = {}
        for signals in frames:
            merged.update(signals)
        self._state = self._build_state(echo, sent_at, merged)
        self._state_rx = now
        self._comm_lost = False
        self._cv.notify_all()

    def _build_state(self, echo: int, sent_at: float, s: dict[str, float]) -> HandState:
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
            self._efforts[self._slot_actuator[m]] = s["MotorTorque"]
            faults = set(flag_names(self._motor_flags[m])) - _INFO_FLAGS
            if faults:
                self._flags_seen.setdefault(names[self._slot_actuator[m]], set()).update(faults)
        self._halted = int(s["HaltedMask"])
        risen = self._halted & ~self._halted_prev
        self._halted_prev = self._halted
        if risen and self._wanted:
            # A motor stopped while the host wanted it running: its watchdog (no demand for
            # 20 ms), unless a fault flag holds it off (that one is in motor_flags).
            for m in range(20):
                if risen >> m & 1 and not set(flag_names(int(self._motor_flags[m]))) - _INFO_FLAGS:
                    self._window["halts"] += 1
        for tip in self._tips:
            if f"{tip}_Valid" not in s:
                continue
            assembler = self._assembler[tip]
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
                reading = self._contact[tip].update(assembler.values(), fresh=fresh)
                if tip in self._tip_finger:
                    self._tactile[self._tip_finger[tip]] = reading
        tactile = {f: self._tactile.get(f, TactileReading(level=0, pressure=0.0)) for f in self._tip_finger}
        flags = [f"{tip}:taring" for tip, contact in self._contact.items() if not contact.tared]
        for m in range(20):
            actuator = names[self._slot_actuator[m]]
            flags += [f"{actuator}:{n}" for n in flag_names(int(self._motor_flags[m]))]
            if self._halted >> m & 1:
                flags.append(f"{actuator}:halted")
        return HandState(
            time=sent_at - self._clock_origin,
            positions=positions,
            velocities=self._velocity.copy(),
            efforts=self._efforts[self._joint_actuator].copy(),
            tactile=tactile,
            flags=tuple(flags),
        )
