"""The typed interfaces every backend implements.

The public logic is written once here; a backend fills a few protected hooks, as python-can's
``BusABC.recv`` calls ``_recv_internal``:

=====================  ==============================  ==========================================
interface              public                          hooks a backend writes
=====================  ==============================  ==========================================
HandInterface          read, command, close, ``with``  _read_state, _write_targets, [_go_limp,
                                                       _close]
GloveInterface         read, stream, close, ``with``   _read_sample, [_close]
TactileInterface       read_tactile, close, ``with``   _read_tactile, [_close]
WorldObserver          observe                         (all of it: it is a single method)
=====================  ==============================  ==========================================

Every read takes ``timeout`` in seconds (None waits forever, 0 polls) and raises
:class:`~handio.errors.DeviceTimeout` when nothing came. Every call after ``close()`` raises
:class:`~handio.errors.HandOperationError`; ``close()`` itself is safe to repeat.
"""

from __future__ import annotations

import math
import threading
import warnings
import weakref
from abc import ABC, abstractmethod
from collections.abc import Iterator, Mapping
from dataclasses import replace
from types import TracebackType

import numpy as np
from numpy.typing import ArrayLike

from handio.clock import Clock, WallClock
from handio.errors import ConfigError, HandOperationError
from handio.health import LinkHealth
from handio.safety import SafetyConfig, SafetyFilter, real_value
from handio.spec import HandSpec
from handio.types import GloveSample, HandState, TactileReading, WatchdogState, WorldSample


class _Closable:
    """Lifecycle shared by every device: closed until ``__init__`` finished, close once."""

    # Counts as closed until the subclass's __init__ calls _mark_open(), so that __del__ and
    # close() never tear down a half-built object.
    _closed = True

    def _mark_open(self) -> None:
        self._closed = False

    @property
    def closed(self) -> bool:
        """True once :meth:`close` ran (or if opening never finished)."""
        return self._closed

    def _check_open(self, what: str) -> None:
        if self._closed:
            raise HandOperationError(f"{type(self).__name__}.{what}() called after close()")

    def close(self) -> None:
        """Release the device. Safe to call more than once."""
        if self._closed:
            return
        self._closed = True
        self._close()

    def _close(self) -> None:
        """Backend hook: release resources (called once)."""

    def __enter__(self):  # noqa: D105
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def __del__(self) -> None:
        if not self._closed:
            warnings.warn(f"{type(self).__name__} was not closed", ResourceWarning, stacklevel=2)
            try:
                self.close()
            except Exception:  # noqa: BLE001 - interpreter shutdown: nothing left to report to
                pass


class HandInterface(_Closable, ABC):
    """A robot hand: read its state, command actuator targets through the safety filter.

    Args:
        spec: the hand's joints, actuators and fingers.
        clock: the clock the hand runs on (wall time for hardware, simulated for MuJoCo).
        safety: safety filter settings (defaults: clamp, spec velocities, 10 N, 0.5 s hold).
        watchdog_thread: poll the watchdog from a background thread. Defaults to on for a
            wall clock; a simulated backend polls from its step function instead.
    """

    def __init__(
        self,
        spec: HandSpec,
        clock: Clock,
        safety: SafetyConfig | None = None,
        *,
        watchdog_thread: bool | None = None,
    ) -> None:
        self.spec = spec
        self.clock = clock
        self.safety = SafetyFilter(spec, safety)
        self._watchdog = WatchdogState.ACTIVE
        self._lock = threading.RLock()
        self._last_tactile: Mapping[str, TactileReading] = {}
        self._stop_watchdog = threading.Event()
        self._watchdog_thread: threading.Thread | None = None
        if watchdog_thread is None:
            watchdog_thread = isinstance(clock, WallClock)
        if watchdog_thread:
            # The thread holds the hand only through a weak reference, and the hand's
            # finalizer stops it: a hand dropped without close() is collected (its __del__
            # warns and closes it) instead of being kept alive by its own watchdog.
            period = min(self.safety.config.watchdog_timeout / 10, 1.0)
            self._watchdog_thread = threading.Thread(
                target=_watchdog_loop,
                args=(weakref.ref(self), self._stop_watchdog, period),
                name=f"{type(self).__name__}-watchdog",
                daemon=True,
            )
            weakref.finalize(self, self._stop_watchdog.set)

    def _mark_open(self) -> None:
        super()._mark_open()
        if self._watchdog_thread is not None:
            self._watchdog_thread.start()

    # -- public API ------------------------------------------------------------------------
    def read(self, timeout: float | None = 1.0) -> HandState:
        """Return the hand's current state.

        Args:
            timeout: seconds to wait for the device (None: forever, 0: poll).

        Raises:
            DeviceTimeout: no state arrived within ``timeout``.
            HandOperationError: the hand is closed or the device failed.
        """
        self._check_open("read")
        state = self._read_state(timeout)
        with self._lock:
            self._poll_watchdog()
            self._last_tactile = state.tactile
            last = self.safety.last_targets
            return replace(state, targets=None if last is None else last.copy(), watchdog=self._watchdog)

    def command(self, targets: Mapping[str, float] | ArrayLike) -> np.ndarray:
        """Send actuator targets through the safety filter; return what was sent.

        Targets are slew-limited against the last target sent, over the time elapsed since:
        a single command far from the current pose moves only as far as the maximum velocity
        allows in that time. Stream targets (as :func:`handio.controller.stream_trial` does)
        to move further.

        Args:
            targets: rad, either a full array in ``spec.actuator_names`` order or a mapping
                of actuator name (with or without prefix) to value; actuators missing from a
                mapping keep their last target.

        Raises:
            SafetyViolation: a target that is not a finite real number (NaN, inf, a string, a
                complex number), the wrong number of values, or a target beyond a limit in
                reject mode.
            ConfigError: an unknown actuator name, or a mapping key that is not a string.
            HandOperationError: the hand is closed or the device failed.
        """
        self._check_open("command")
        with self._lock:
            if self.safety.last_targets is None:
                state = self._read_state(1.0)
                self.safety.seed(self.spec.actuator_positions(state.positions), self.clock.now())
                self._last_tactile = state.tactile
            full = self._as_array(targets)
            safe = self.safety.filter(full, self.clock.now(), self._last_tactile)
            self._watchdog = WatchdogState.ACTIVE
            self._write_targets(safe)
            return safe

    def link_health(self, reset: bool = False) -> LinkHealth | None:
        """The link's health since open (or since the last ``reset=True``), live.

        Args:
            reset: start a new window after this one (``stream_trial`` does, at a trial's start).

        Returns:
            None for a hand without a link (simulation, the fake hand); a driver with a bus or a
            socket overrides this.
        """
        return None

    def wait_ready(self, timeout: float = 5.0) -> None:
        """Block until the hand's readings mean what they say (e.g. tactile sensors tared).

        Call it once after opening, with nothing touching the fingertips, before trials are
        scored. Most backends are ready at once; a hand with BioTacs tares them here.

        Raises:
            DeviceTimeout: not ready within ``timeout`` s.
        """
        self._check_open("wait_ready")

    # -- hooks -----------------------------------------------------------------------------
    @abstractmethod
    def _read_state(self, timeout: float | None) -> HandState:
        """Backend hook: the newest state (``targets``/``watchdog`` are filled in by ``read``).

        Raises:
            DeviceTimeout: nothing within ``timeout``.
        """

    @abstractmethod
    def _write_targets(self, targets: np.ndarray) -> None:
        """Backend hook: send safe targets (rad, actuator order) to the device."""

    def _go_limp(self) -> None:
        """Backend hook: switch the actuators off. Without it the watchdog holds instead."""
        raise NotImplementedError

    # -- watchdog --------------------------------------------------------------------------
    def _poll_watchdog(self) -> None:
        """Act on an expired watchdog; backends call this from their step or reader loop."""
        if self._watchdog is not WatchdogState.ACTIVE:
            return
        if not self.safety.watchdog_expired(self.clock.now()):
            return
        if self.safety.config.watchdog_action == "limp":
            try:
                self._go_limp()
                self._watchdog = WatchdogState.LIMP
                return
            except NotImplementedError:
                pass  # holding the last safe targets is the safe fallback
        self._watchdog = WatchdogState.HOLDING

    def _watchdog_due_step(self, steps: int) -> int | None:
        """The first step count at which the watchdog expires (None while it cannot).

        A simulated backend hands this to its :class:`~handio.clock.SimClock` as ``due``.
        """
        last = self.safety.last_command_time
        timestep = getattr(self.clock, "timestep", None)
        if self._watchdog is not WatchdogState.ACTIVE or last is None or timestep is None:
            return None
        # Start just below the deadline and walk up with the filter's own test, so rounding
        # cannot move the expiry by a step against a per-step poll.
        due = max(steps + 1, math.floor((last + self.safety.config.watchdog_timeout) / timestep))
        while not self.safety.watchdog_expired(due * timestep):
            due += 1
        return due

    def _watchdog_tick(self) -> None:
        with self._lock:
            if not self.closed:
                self._poll_watchdog()

    def close(self) -> None:
        """Stop the watchdog thread and release the device. Safe to repeat."""
        self._stop_watchdog.set()
        super().close()

    # -- helpers ---------------------------------------------------------------------------
    def _as_array(self, targets: Mapping[str, float] | ArrayLike) -> ArrayLike:
        """A mapping filled up from the last targets; an array as given (the filter checks it)."""
        if not isinstance(targets, Mapping):
            return targets
        assert self.safety.last_targets is not None
        full = self.safety.last_targets.copy()
        for name, value in targets.items():
            if not isinstance(name, str):
                raise ConfigError(
                    f"targets: key {name!r} is not an actuator name; use names such as "
                    f"{self.spec.actuator_names[0]!r} or an array in actuator order"
                )
            i = self.spec.actuator_index(name)
            full[i] = real_value(self.spec.actuator_names[i], value)
        return full


def _watchdog_loop(ref: weakref.ref[HandInterface], stop: threading.Event, period: float) -> None:
    """Poll a hand's watchdog every ``period`` s until stopped or the hand is gone.

    A module function, not a bound method: a bound method as the thread's target would keep
    the hand alive for as long as the thread runs, which is forever if nobody closes it.
    """
    while not stop.wait(period):
        hand = ref()
        if hand is None:
            return
        hand._watchdog_tick()
        del hand  # hold no reference while waiting


class GloveInterface(_Closable, ABC):
    """A data-glove: raw sensor records in the layout's wire order.

    Subclasses set ``self.sensor_names`` (wire order) and call ``_mark_open()``.
    """

    sensor_names: tuple[str, ...] = ()

    def read(self, timeout: float | None = 1.0) -> GloveSample:
        """Return the next glove record.

        Raises:
            DeviceTimeout: no record within ``timeout`` s.
            ProtocolError: the glove answered with an error or malformed bytes.
        """
        self._check_open("read")
        return self._read_sample(timeout)

    def stream(self, timeout: float | None = 1.0) -> Iterator[GloveSample]:
        """Yield records until the glove is closed; each wait is bounded by ``timeout``."""
        while not self.closed:
            yield self.read(timeout)

    @abstractmethod
    def _read_sample(self, timeout: float | None) -> GloveSample:
        """Backend hook: the next record, or DeviceTimeout."""


class TactileInterface(_Closable, ABC):
    """Fingertip tactile sensors (BioTac on the thesis's hand)."""

    def read_tactile(self, timeout: float | None = 1.0) -> dict[str, TactileReading]:
        """Return the newest reading per fingertip.

        Raises:
            DeviceTimeout: nothing within ``timeout`` s.
        """
        self._check_open("read_tactile")
        return self._read_tactile(timeout)

    @abstractmethod
    def _read_tactile(self, timeout: float | None) -> dict[str, TactileReading]:
        """Backend hook: the newest readings."""


class WorldObserver(ABC):
    """Something that sees the manipulated object: the simulator, trackers, a camera."""

    @abstractmethod
    def observe(self) -> WorldSample:
        """The object's pose and the fingertip contacts now."""
