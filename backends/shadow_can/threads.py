"""The bodies of the host driver's two threads: the cycle (what goes out each slot) and the reader
(what comes back), with the link's failure causes.

:class:`LinkThreads` is the half of :class:`~backends.shadow_can.driver.ShadowCanHand` that runs
off the caller's thread; the driver (the :class:`~handio.interface.HandInterface` adapter) sets
the attributes declared here and starts the threads. Everything shared is read and written under
``_cv``. The cycle is paced by :class:`~backends.shadow_can.cycle.CycleThread` and pipelined:
answers are matched by sequence in :class:`~backends.shadow_can.answers.AnswerMatcher`.
"""

from __future__ import annotations

import logging
import socket
import threading
import time
from collections import deque
from collections.abc import Callable

import can

from backends.shadow_can.answers import AnswerMatcher
from backends.shadow_can.cycle import image_text, socket_closed
from backends.shadow_can.link import _CAN_ERR_BUSOFF, _fatal_cause
from backends.shadow_can.protocol import ShadowCanCodec
from backends.shadow_can.state import StatusDecoder
from handio.errors import ProtocolError
from handio.types import HandState

_log = logging.getLogger("backends.shadow_can.driver")

MAX_HOLD_S = 0.010
"""Longest time, s, the cycle holds images back for a full pipeline: half the motors' 20 ms
watchdog, so a slow hand keeps its demand."""


class LinkThreads:
    """The cycle thread's tick and the reader thread's loop, on the driver's shared state."""

    bus: can.BusABC
    codec: ShadowCanCodec
    answer_timeout: float
    pipeline: int
    sent_observers: list[Callable[[can.Message], None]]
    last_exception: BaseException | None
    _cv: threading.Condition
    _stop: threading.Event
    _answers: AnswerMatcher
    _decoder: StatusDecoder
    _counts: dict[str, int]
    _window: dict[str, float]
    _rotation: tuple[int, ...]
    _socket: socket.socket | None
    _targets: dict[str, float] | None
    _demand: bool
    _wanted: bool
    _cycle: int
    _comm_lost: bool
    _fatal: str | None
    _state: HandState | None
    _state_rx: float
    _opened_at: float
    _clock_origin: float
    _last_frame_rx: float
    _busoff_rx: float
    _slow: deque[dict[str, float]]
    _heartbeat_state: int | None

    def _cause(self, now: float) -> str:
        """Why nothing timely comes back (called under the lock)."""
        if self._fatal is not None:
            return self._fatal
        if now - self._busoff_rx <= 2 * self.answer_timeout:
            return "bus-off"
        if now - self._answers.late_at <= 2 * self.answer_timeout:
            return (
                f"hand answers late: {self._answers.late_delay * 1e3:.0f} ms after the command "
                f"(answer_timeout {self.answer_timeout} s)"
            )
        silent = now - max(self._state_rx, self._opened_at)
        # Frames well after the last status image, and lately: the hand talks but skips cycles.
        if self._last_frame_rx - self._state_rx > self.answer_timeout / 2 and now - self._last_frame_rx < silent / 2:
            return f"hand not answering its cycles for {silent:.3f} s (other frames still arrive)"
        return f"hand silent for {silent:.3f} s"

    def _send(self, frame: can.Message) -> None:
        try:
            self.bus.send(frame)
        except (can.CanError, OSError) as exc:
            self._bus_failed(exc)

    def _bus_failed(self, exc: Exception) -> str | None:
        """Count a failed send or read; one that means the link is gone (a reset, a closed server) ends it.

        Returns:
            Why the link is gone, or None where the error may pass (the bus is still there).
        """
        cause = _fatal_cause(exc)
        with self._cv:
            self._counts["bus"] += 1
            if cause is not None and not self._stop.is_set():
                self._set_fatal(cause)
        self.last_exception = exc
        return cause

    def _set_fatal(self, cause: str) -> None:
        """The link is gone for good (called under the lock): stop the threads, wake readers."""
        if self._fatal is None:
            self._fatal = cause
            if not self._comm_lost:
                self._comm_lost = True
                self._counts["timeouts"] += 1
        self._demand = False
        self._cv.notify_all()

    def _one_cycle(self, now: float) -> None:
        """One cycle at ``now``, s (the cycle thread's tick): judge the link, send the image."""
        with self._cv:
            self._answers.expire(now)
            if self._answers.counts["sent"] and now - max(self._state_rx, self._opened_at) > self.answer_timeout:
                if not self._comm_lost:
                    self._comm_lost = True
                    self._counts["timeouts"] += 1
                    self._demand = False  # halt, as Shadow's loop does on a communication error
                    _log.info("shadow-can: link lost: %s", self._cause(now))
                self._cv.notify_all()
            # Pipelined: the image goes out in its slot whether or not the previous one was
            # answered, unless `pipeline` are unanswered: a hand that far behind answers only the
            # newest, and every image costs it time. Never longer than MAX_HOLD_S.
            inflight = self._answers.inflight
            if len(inflight) >= self.pipeline and now - next(reversed(inflight.values())) < MAX_HOLD_S:
                self._counts["held"] += 1
                return
            cycle = self._cycle = (self._cycle + 1) & 0xFFFF
            targets = self._targets if self._demand else None
            tactile_type = self._rotation[cycle % len(self._rotation)]
            self._answers.sent(cycle, now)
        frames = self.codec.encode_command(cycle, tactile_type, targets)
        if self._socket is not None:
            self._send_image(frames)
        else:
            for frame in frames:
                self._send(frame)

    def _send_image(self, frames: list[can.Message]) -> None:
        """socketcand: the whole command image in one TCP write (:func:`~backends.shadow_can.cycle.image_text`)."""
        try:
            assert self._socket is not None
            self._socket.sendall(image_text(frames))
            # These frames went around bus.send: whoever watches what the hand sends (a bus
            # log, handio.canlog) is told here.
            for observer in self.sent_observers:
                for frame in frames:
                    observer(frame)
        except OSError as exc:
            self._bus_failed(exc)

    def _read_loop(self) -> None:
        while not self._stop.is_set() and self._fatal is None:
            asked = time.perf_counter()
            try:
                msg = self.bus.recv(0.05)
            except (can.CanError, OSError, ValueError) as exc:
                if self._bus_failed(exc) is not None:
                    return  # nothing more will come: stop rather than spin on the error
                self._stop.wait(0.01)  # a dead interface raises at once: don't spin
                continue
            if msg is not None:
                self._on_frame(msg, time.perf_counter())
            elif (
                time.perf_counter() - asked < 0.025
                and (cause := socket_closed(self._socket, self._stop.is_set())) is not None
            ):
                # python-can's socketcand client returns None at once, forever, at EOF.
                with self._cv:
                    if not self._stop.is_set():
                        self._set_fatal(cause)
                return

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
                self._answers.frame(msg.arbitration_id, signals)

    def _close_image(self, close: dict[str, float], now: float) -> None:
        """Called under the lock with the frame that echoes a cycle."""
        late_before = self._answers.counts["late_answered"]
        answer = self._answers.close(close, now)
        if answer is None:
            if self._answers.counts["late_answered"] > late_before:
                self._window["max_late"] = max(self._window["max_late"], self._answers.late_delay)
            return
        if answer.complete:
            w = self._window
            w["longest_gap"] = max(w["longest_gap"], now - max(self._state_rx, w["start"]))
        self._state = self._decoder.build(
            answer.echo, answer.sent_at - self._clock_origin, answer.signals, self._wanted
        )
        self._state_rx = now
        self._comm_lost = False
        self._cv.notify_all()
