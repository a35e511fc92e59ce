"""Tools for testing backends: the conformance suite and a kinematic fake hand.

Every hand backend in this project passes :func:`check_hand` and every glove backend
:func:`check_glove` (``tests/test_conformance.py`` runs them on each registered backend); a
third-party backend's authors can run them in their own CI::

    from handio.testing import check_glove, check_hand
    check_hand(lambda: MyHand(...))
    check_glove(lambda: MyGlove(...))

:func:`eventually` waits for what a driver's threads do, for tests that must hold on a loaded
machine.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from pydantic import Field

from handio.clock import Clock, SimClock, WallClock
from handio.errors import DeviceTimeout, HandOperationError, SafetyViolation
from handio.interface import GloveInterface, HandInterface
from handio.registry import BackendURL, URLOptions, check_options
from handio.safety import SafetyConfig
from handio.spec import HandSpec, load_hand_spec
from handio.types import HandState, TactileReading


def eventually(condition: Callable[[], bool], timeout: float = 2.0) -> bool:
    """Poll ``condition`` every 5 ms until it holds or ``timeout`` s pass; its last value.

    A driver's cycle and receive threads run at 500 Hz to 1 kHz; on a loaded machine a cycle may
    come tens of milliseconds late, so a test waits for what a cycle does, not a fixed time.
    """
    deadline = time.perf_counter() + timeout
    while not condition():
        if time.perf_counter() >= deadline:
            return False
        time.sleep(0.005)
    return True


def check_hand(open_hand: Callable[[], HandInterface], *, read_timeout: float = 1.0) -> None:
    """Run the conformance checks on a backend; raise AssertionError naming the failed one.

    Args:
        open_hand: makes a fresh, open hand (called twice: the lifecycle check closes one).
        read_timeout: the timeout each read must honour, s.
    """
    hand = open_hand()
    try:
        spec = hand.spec
        began = time.perf_counter()
        state = hand.read(read_timeout)
        took = time.perf_counter() - began
        assert took <= read_timeout + 0.5, f"read took {took:.3f} s with timeout {read_timeout} s"
        for name in ("positions", "velocities", "efforts"):
            array = getattr(state, name)
            assert array.shape == (spec.n_joints,), f"state.{name} has shape {array.shape}"
            assert np.isfinite(array).all(), f"state.{name} is not finite: {array}"

        huge = np.where(np.arange(spec.n_actuators) % 2 == 0, 1e6, -1e6)
        for _ in range(3):
            sent = hand.command(huge)
            assert np.all(sent >= spec.actuator_lower) and np.all(sent <= spec.actuator_upper), (
                f"command sent targets outside the limits: {sent}"
            )
        state = hand.read(read_timeout)
        assert state.targets is not None, "state.targets is None after a command"
        assert np.all(state.targets >= spec.actuator_lower), "state.targets below lower limits"
        assert np.all(state.targets <= spec.actuator_upper), "state.targets above upper limits"

        before = state.targets.copy()
        bad = before.copy()
        bad[0] = np.nan
        try:
            hand.command(bad)
        except SafetyViolation:
            pass
        else:
            raise AssertionError("a NaN target was accepted")
        after = hand.read(read_timeout).targets
        assert after is not None and np.array_equal(after, before), "NaN command changed targets"

        hand.command({spec.actuator_names[-1]: float(spec.actuator_lower[-1])})
    finally:
        hand.close()
    hand.close()  # a second close must be harmless
    for call in (lambda: hand.read(read_timeout), lambda: hand.command(np.zeros(spec.n_actuators))):
        try:
            call()
        except HandOperationError:
            continue
        raise AssertionError("a call after close() did not raise HandOperationError")

    with open_hand() as second:
        second.read(read_timeout)
    assert second.closed, "the context manager did not close the hand"


def check_glove(open_glove: Callable[[], GloveInterface], *, read_timeout: float = 1.0, reads: int = 20) -> None:
    """Run the glove conformance checks on a backend; raise AssertionError naming the failed one.

    A glove passes when each read returns within its timeout a sample with one finite value per
    sensor of its layout (``sensor_names``), the samples' times increase, a second ``close()``
    is harmless, a read after close raises :class:`~handio.errors.HandOperationError` and the
    context manager closes the glove.

    Args:
        open_glove: makes a fresh, open glove (called twice: the lifecycle check closes one).
        read_timeout: the timeout each read must honour, s.
        reads: how many samples to read and check.
    """
    glove = open_glove()
    try:
        names = tuple(glove.sensor_names)
        assert names, "the glove has no sensor_names (its layout's wire order)"
        assert len(set(names)) == len(names), f"sensor_names repeat a name: {names}"
        last = -np.inf
        for i in range(reads):
            began = time.perf_counter()
            sample = glove.read(read_timeout)
            took = time.perf_counter() - began
            # The 0.5 s margin is what a loaded machine adds to a thread's wake-up.
            assert took <= read_timeout + 0.5, f"read {i} took {took:.3f} s with timeout {read_timeout} s"
            raw = np.asarray(sample.raw)
            assert raw.shape == (len(names),), f"sample {i}: raw has shape {raw.shape}, the layout {len(names)} sensors"
            assert np.isfinite(raw.astype(float)).all(), f"sample {i}: raw is not finite: {raw}"
            assert np.isfinite(sample.time), f"sample {i}: time is {sample.time}"
            assert sample.time > last, f"sample {i}: time {sample.time} does not increase (previous {last})"
            last = sample.time
    finally:
        glove.close()
    glove.close()  # a second close must be harmless
    try:
        glove.read(read_timeout)
    except HandOperationError:
        pass
    else:
        raise AssertionError("a read after close() did not raise HandOperationError")

    with open_glove() as second:
        second.read(read_timeout)
    assert second.closed, "the context manager did not close the glove"


class FakeHandOptions(URLOptions):
    """``fake://`` URL options (and the constructor's bounds)."""

    tau: float = Field(
        default=0.05,
        ge=1e-3,
        le=3600.0,
        description="time constant of the joint response, s; 0 would divide by zero, a "
        "negative one overshoots past the targets and the joint limits",
    )


class FakeHand(HandInterface):
    """A kinematic hand: joints follow their targets with first-order dynamics.

    No physics, no device: positions are computed from the clock when read, so it runs on a
    :class:`~handio.clock.WallClock` (the default, like real hardware) or any other clock.
    It exists to show that controller code runs unchanged on a wall-clock backend, and to
    test the safety layer.

    Args:
        spec: the hand (default Shadow E right).
        clock: defaults to a wall clock.
        tau: time constant of the joint response, s.
        safety: safety filter settings.
        start: actuator positions at t = 0, rad (default: the middle of each range's lower
            quarter, a relaxed open hand).
        stalled: if True, reads time out (a hand that stopped answering).
    """

    def __init__(
        self,
        spec: HandSpec | None = None,
        clock: Clock | None = None,
        *,
        tau: float = 0.05,
        safety: SafetyConfig | None = None,
        start: np.ndarray | None = None,
        stalled: bool = False,
    ) -> None:
        options = check_options(FakeHandOptions, {"tau": tau}, "FakeHand")
        spec = spec or load_hand_spec()
        lo, hi = spec.lower, spec.upper
        q = np.clip(np.zeros(spec.n_joints), lo, hi) if start is None else np.asarray(start, float)
        super().__init__(spec, clock or WallClock(), safety)
        self.tau = options.tau
        self.stalled = stalled
        self._q = q
        self._goal = self._q.copy()
        self._t = self.clock.now()
        self.limp = False
        self._mark_open()

    @classmethod
    def simulated(cls, timestep: float = 0.001, **kwargs: object) -> FakeHand:
        """A FakeHand on a stepped :class:`~handio.clock.SimClock` whose watchdog acts at its
        exact step, as a simulator backend's does (keyword arguments as the constructor's).
        """
        hand: FakeHand | None = None

        def due(steps: int) -> int | None:
            return hand._watchdog_due_step(steps) if hand is not None else None

        def check() -> None:
            assert hand is not None
            hand._poll_watchdog()

        hand = cls(clock=SimClock(timestep, lambda n: None, due=due, check=check), **kwargs)  # type: ignore[arg-type]
        return hand

    @classmethod
    def from_url(cls, url: BackendURL, **overrides: object) -> FakeHand:
        """``fake://?tau=0.05``: a kinematic hand on the wall clock (options: :class:`FakeHandOptions`)."""
        return cls(**{**url.options(FakeHandOptions).model_dump(), **overrides})  # type: ignore[arg-type]

    def _advance(self) -> np.ndarray:
        now = self.clock.now()
        dt = max(now - self._t, 0.0)
        velocity = np.zeros_like(self._q)
        if not self.limp and dt > 0:
            alpha = 1.0 - np.exp(-dt / self.tau)
            new = self._q + alpha * (self._goal - self._q)
            velocity = (new - self._q) / dt
            self._q = new
        self._t = now
        return velocity

    def _read_state(self, timeout: float | None) -> HandState:
        if self.stalled:
            if timeout:
                time.sleep(timeout)
            raise DeviceTimeout(f"FakeHand: no state within {timeout} s (stalled)")
        velocity = self._advance()
        return HandState(
            time=self._t,
            positions=self._q.copy(),
            velocities=velocity,
            efforts=np.zeros_like(self._q),
            tactile={f: TactileReading(level=0, pressure=0.0) for f in self.spec.finger_names},
        )

    def _write_targets(self, targets: np.ndarray) -> None:
        self._advance()
        self.limp = False
        goal = self._goal.copy()
        for a, act in enumerate(self.spec.actuators):
            idx = [self.spec.joint_index(j) for j in act.joints]
            # A coupled J0 target is split evenly over J1 and J2, as Shadow's simulated
            # transmission does.
            goal[idx] = targets[a] / len(idx)
        self._goal = np.clip(goal, self.spec.lower, self.spec.upper)

    def _go_limp(self) -> None:
        self._advance()
        self.limp = True


class ReadyProcess:
    """A ``handio`` command in a subprocess that announced itself with a ``ready ...`` line.

    ``handio vcan-server`` and ``handio virtual-hand`` print that line once they serve; tests
    across processes start them with this and read the port from :attr:`ready`.

    Args:
        *args: the command's arguments after ``handio`` (``"vcan-server", "--port", "0"``).
        timeout: seconds to wait for the line.
        cwd: the working folder of the subprocess.

    Raises:
        AssertionError: no line within ``timeout``, or a line that is not ``ready ...``.
    """

    def __init__(self, *args: str, timeout: float = 60.0, cwd: str | None = None) -> None:
        import os
        import selectors
        import subprocess
        import sys
        from pathlib import Path

        handio = str(Path(sys.executable).parent / "handio")  # the installed console script
        self.proc = subprocess.Popen(
            [handio, *args],
            cwd=cwd,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env={**os.environ, "PYTHONUNBUFFERED": "1"},
        )
        assert self.proc.stdout is not None and self.proc.stderr is not None
        selector = selectors.DefaultSelector()
        selector.register(self.proc.stdout, selectors.EVENT_READ)
        if not selector.select(timeout):
            self.stop()
            raise AssertionError(f"{args[0]} did not start within {timeout} s")
        self.ready = self.proc.stdout.readline().strip()
        if not self.ready.startswith("ready"):
            self.stop()
            raise AssertionError(f"{args[0]} failed: {self.ready!r} {self.proc.stderr.read()}")

    def stop(self) -> int:
        """SIGTERM (SIGKILL after 10 s); returns the exit status."""
        import signal
        import subprocess

        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)
        for stream in (self.proc.stdout, self.proc.stderr):
            if stream is not None:
                stream.close()
        return self.proc.returncode
