"""The host driver: :class:`ShadowCanHand`, a :class:`~handio.interface.HandInterface` on any
python-can bus.

Two threads, as a real-time EtherCAT master and python-can's ``Notifier`` split the work:

* the **cycle thread** (:class:`~backends.shadow_can.cycle.CycleThread`) sends one command image
  per slot of its :class:`~backends.shadow_can.schedule.Schedule`: the newest safe targets (or no
  demand before the first command and after :meth:`_go_limp`), the cycle counter, and the
  BioTac request type of the rotation. It does not wait for the previous answer: cycles are
  pipelined and answers matched by sequence (:mod:`backends.shadow_can.answers`), so a round
  trip longer than a period costs latency, not cycles;
* the **reader thread** decodes every frame through the DBC; the frame that echoes a cycle's
  counter closes its status image, which :class:`~backends.shadow_can.state.StatusDecoder`
  turns into a :class:`~handio.types.HandState`. A cycle whose complete image did not come back
  within ``answer_timeout`` is a lost cycle.

When nothing came back for ``answer_timeout`` the link counts as lost: reads raise
:class:`~handio.errors.DeviceTimeout` saying for how long, the host stops demanding motion (as
Shadow's EtherCAT loop halts the motors on a communication error) until the next
:meth:`command`, and :attr:`ShadowCanHand.link` and :attr:`ShadowCanHand.last_state` say so.

BioTac taring: the palm sends PDC once per rotation of the tactile request types (11 cycles for
19 electrodes), so a tare of ``tare_samples`` takes ``(tare_samples + 1) * 11 / rate_hz``
seconds after the first status image, the extra rotation filling in every channel: 1.06 s at
the classic bus's 250 Hz with the default 23 samples, 0.26 s at CAN FD's 1 kHz. Until then the
tip reads level 0 and ``HandState.flags`` holds ``"<tip>:taring"``;
:meth:`ShadowCanHand.wait_tared` blocks until every tip is tared. Start the driver with the
fingertips free and place the object after that, as an operator does.
"""

from __future__ import annotations

import logging
import threading
import time
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import replace
from typing import Any

import can
import numpy as np

from backends.biotac.palm import rotation
from backends.biotac.spi import BiotacValues
from backends.shadow_can.answers import AnswerMatcher
from backends.shadow_can.calibration import JointCalibration
from backends.shadow_can.cycle import CycleThread, socketcand_socket
from backends.shadow_can.link import _BUS_OPTIONS, LinkStatus, ShadowCanOptions
from backends.shadow_can.protocol import CLASSIC_ONLY, BusConfig, ProtocolConfig, ShadowCanCodec, load_protocol
from backends.shadow_can.state import StatusDecoder
from backends.shadow_can.threads import LinkThreads
from handio.clock import WallClock
from handio.errors import ConfigError, DeviceTimeout, HandInitializationError, HandOperationError, ProtocolError
from handio.health import LinkHealth, percentile
from handio.interface import HandInterface
from handio.registry import BackendURL, check_options
from handio.safety import SafetyConfig
from handio.spec import HandSpec, load_hand_spec
from handio.types import HandState

_log = logging.getLogger(__name__)


class ShadowCanHand(LinkThreads, HandInterface):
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
        pipeline: most command images unanswered at once. A tick with that many in flight is
            held back (a hand that is behind would skip all but the newest, and each costs it
            time), but one goes out at least every :data:`~backends.shadow_can.threads.MAX_HOLD_S`,
            inside the motors' 20 ms watchdog. The default, 4, covers a round trip of four periods.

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
        pipeline: int = 4,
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
            {"rate": rate_hz or self.bus_config.rate_hz, "answer_timeout": answer_timeout, "pipeline": pipeline},
            "ShadowCanHand",
        )
        self.rate_hz = float(checked.rate or self.bus_config.rate_hz)
        self.answer_timeout = answer_timeout
        self.pipeline = checked.pipeline
        self.velocity_tau = velocity_tau
        self.codec = ShadowCanCodec(self.bus_config)
        self.calibration = calibration or JointCalibration.load(spec.name, self.protocol.sensor_channels)
        self.calibration = calibration or JointCalibration.load(spec.name, self.protocol.sensor_channels)
        self._rotation = rotation(self.protocol.tactile_electrodes)
        self._decoder = StatusDecoder(spec, self.protocol, self.calibration, self.rate_hz, velocity_tau, tare_samples)
        self._slot_actuator = self._decoder.slot_actuator
        self._answers = AnswerMatcher(self.codec.hand_ids - {self.codec.status_close_id}, answer_timeout)

        self._cv = threading.Condition()
        self._targets: dict[str, float] | None = None
        self._demand = False
        self._cycle = 0
        self._state: HandState | None = None
        self._state_rx = -np.inf
        self._slow: deque[dict[str, float]] = deque(maxlen=16)
        self._heartbeat_state: int | None = None
        # Counts the reader and the senders keep (the answers' are in self._answers.counts).
        self._counts = dict.fromkeys(("bus", "protocol", "timeouts", "held"), 0)
        self._comm_lost = False
        # Link health (handio.health.LinkHealth): causes, late answers, halts, flags.
        self._fatal: str | None = None
        self._last_frame_rx = -np.inf
        self._busoff_rx = -np.inf
        self._wanted = False
        self._window: dict[str, float] = {}
        self._window_counts: dict[str, int] = {}
        self.last_exception: BaseException | None = None

        if bus is None:
            kwargs: dict[str, Any] = dict(bus_options or {})  # interface-specific can.Bus options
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
        self._socket = socketcand_socket(bus)
        self.sent_observers: list[Callable[[can.Message], None]] = []
        """Called with each frame the host sends around ``bus.send`` (socketcand's one-write images)."""
        self._stop = threading.Event()
        self._reader = threading.Thread(target=self._read_loop, name="ShadowCanHand-reader", daemon=True)
        self._cycle_thread = CycleThread(self.rate_hz, self._one_cycle, self._stop, lambda: self._fatal is None)
        self._cycler = self._cycle_thread.thread
        self._new_window(self._opened_at)
        self._reader.start()
        self._cycle_thread.start()
        self._mark_open()
        try:
            self._read_state(connect_timeout)
        except (DeviceTimeout, HandOperationError) as exc:
            with self._cv:
                late, delay = self._answers.counts["late_answered"], self._window["max_late"]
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
        ``answer_timeout`` (s), ``pipeline`` (images in flight), and, passed to ``can.Bus``:
        ``host``, ``port``, ``tcp_tune``, ``bitrate``, ``data_bitrate``, ``receive_own_messages``.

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
            "pipeline": parsed.pipeline,
            "bus_options": {k: getattr(parsed, k) for k in _BUS_OPTIONS if k in parsed.model_fields_set},
        }
        options.update(overrides)
        return cls(**options)  # type: ignore[arg-type]

    # -- public extras ---------------------------------------------------------------------
    @property
    def link(self) -> LinkStatus:
        """Counters and the link's health now."""
        with self._cv:
            c, a = self._counts, self._answers.counts
            return LinkStatus(
                cycles_sent=a["sent"],
                cycles_complete=a["complete"],
                lost_cycles=a["lost"],
                lost_frames=a["lost_frames"],
                late_echoes=a["late"],
                hand_missed_targets=a["hand_missed"],
                bus_errors=c["bus"],
                protocol_errors=c["protocol"],
                timeouts=c["timeouts"],
                comm_lost=self._comm_lost,
                answer_age=time.perf_counter() - self._state_rx,
                hand_state=self._heartbeat_state,
                skipped_slots=self._cycle_thread.schedule.skipped,
            )

    @property
    def round_trips(self) -> deque[float]:
        """Seconds from a command image's send to its complete status image, newest last."""
        return self._answers.round_trips

    def link_health(self, reset: bool = False) -> LinkHealth:
        """The link's health since open or the last ``reset=True`` (:class:`handio.health.LinkHealth`).

        Args:
            reset: start a new window after reading this one.
        """
        schedule = self._cycle_thread.schedule
        with self._cv:
            now = time.perf_counter()
            w, base = self._window, self._window_counts
            c = {**self._counts, **self._answers.counts, **self._schedule_counts()}
            delta = {k: c[k] - base[k] for k in c}
            late = delta["late_answered"]
            gap = now - max(self._state_rx, w["start"])
            # The window's newest entries: deques take a copy at once under the interpreter lock.
            lateness = list(schedule.lateness)[-delta["started"] :] if delta["started"] else []
            trips = list(self._answers.round_trips)[-delta["complete"] :] if delta["complete"] else []
            health = LinkHealth(
                cycles_sent=delta["sent"],
                late=late,
                lost=delta["lost"] - late,
                longest_gap_s=max(w["longest_gap"], gap),
                watchdog_halts=self._decoder.halts,
                motor_flags={a: tuple(sorted(f)) for a, f in self._decoder.flags_seen.items()},
                link_losses=delta["timeouts"],
                max_late_s=w["max_late"],
                answer_timeout_s=self.answer_timeout,
                period_s=schedule.period,
                skipped=delta["skipped"],
                held=delta["held"],
                late_starts=delta["late_starts"],
                after_next_sync=delta["after_next_sync"],
                jitter_s=percentile(lateness),
                round_trip_s=percentile(trips),
                cause=self._cause(now) if self._comm_lost or self._fatal else None,
            )
            if reset:
                self._new_window(now)
        return health

    def _schedule_counts(self) -> dict[str, int]:
        schedule = self._cycle_thread.schedule
        return {"started": schedule.started, "skipped": schedule.skipped, "late_starts": schedule.late}

    def _new_window(self, now: float) -> None:
        """Start a new health window at ``now``, s (under the lock, or before the threads run)."""
        self._window = {"start": now, "longest_gap": 0.0, "max_late": 0.0}
        self._window_counts = {**self._counts, **self._answers.counts, **self._schedule_counts()}
        self._decoder.reset_window()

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
            return self._decoder.tared

    def tare(self) -> None:
        """Re-tare every fingertip from the next fresh samples (call it with nothing touching)."""
        with self._cv:
            self._decoder.tare()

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
            while not self._decoder.tared:
                remaining = deadline - time.perf_counter()
                if remaining <= 0:
                    taring = self._decoder.taring()
                    raise DeviceTimeout(
                        f"shadow-can: BioTac tare not complete within timeout={timeout} s (fresh PDC "
                        f"samples: {taring}; one arrives every {len(self._rotation)} answered cycles at "
                        f"{self.rate_hz:g} Hz, {self._answers.counts['lost']} cycles lost)"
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
            return self._decoder.biotac()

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
                    return replace(self._state, lost_cycles=self._answers.counts["lost"], errors=link_errors)
                if self.closed:
                    raise HandOperationError("ShadowCanHand.read() called after close()")
                if self._fatal is not None:
                    raise HandOperationError(
                        f"shadow-can: link lost: {self._fatal} ({self._answers.counts['lost']} cycles lost)"
                    )
                if self._comm_lost and self._state is not None:
                    # Lost once up: an error now (answer_timeout plus at most one cycle after
                    # the last answer), not after the caller's whole timeout.
                    raise DeviceTimeout(
                        f"shadow-can: no answer from the hand: {self._cause(now)} (link lost; last status image "
                        f"{age:.3f} s ago; answer_timeout {self.answer_timeout} s, "
                        f"{self._answers.counts['lost']} cycles lost)"
                    )
                if deadline is not None and now >= deadline:
                    what = "no status image yet" if self._state is None else f"last status image {age:.3f} s ago"
                    raise DeviceTimeout(
                        f"shadow-can: no answer from the hand ({what}; answer_timeout "
                        f"{self.answer_timeout} s, {self._answers.counts['lost']} cycles lost)"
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
