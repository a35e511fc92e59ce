"""Conformance of every registered backend: :func:`~handio.testing.check_hand` on each hand,
:func:`~handio.testing.check_glove` on each glove, each opened by its URL through the registry.

A backend registered in ``handio.backends`` (pyproject's entry points, or a plugin installed
beside handio) with no recipe here FAILS: a new backend cannot skip the suite. A recipe is a
context manager that brings up what the backend talks to (a simulator, the firmware emulator on
python-can's in-process ``virtual`` bus, the glove emulator on a pseudo-terminal) and yields a
function that opens a fresh device.
"""

from __future__ import annotations

import dataclasses
import itertools
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import numpy as np
import pytest

from handio.errors import HandOperationError
from handio.interface import GloveInterface, HandInterface
from handio.registry import available_backends, backend_class, open_glove, open_hand
from handio.testing import FakeHand, check_glove, check_hand
from handio.types import GloveSample

_channels = itertools.count()


@contextmanager
def _fake() -> Iterator[Callable[[], HandInterface]]:
    yield lambda: open_hand("fake://")


@contextmanager
def _mujoco() -> Iterator[Callable[[], HandInterface]]:
    yield lambda: open_hand("mujoco://screw_cap?seed=1")


@contextmanager
def _shadow_can() -> Iterator[Callable[[], HandInterface]]:
    import can

    from backends.shadow_can import HandFirmware, VirtualHand

    channel = f"conformance-{next(_channels)}"
    virtual = VirtualHand(can.Bus(interface="virtual", channel=channel), HandFirmware(bus="fd")).start()
    try:
        yield lambda: open_hand(f"shadow-can://?interface=virtual&channel={channel}&bus=fd")
    finally:
        virtual.stop()


@contextmanager
def _cyberglove() -> Iterator[Callable[[], GloveInterface]]:
    from backends.cyberglove import GloveEmulator

    with GloveEmulator() as emu:
        yield lambda: open_glove(f"cyberglove://{emu.port}?rate=100&timestamp=1")


HAND_RECIPES = {"fake": _fake, "mujoco": _mujoco, "shadow-can": _shadow_can}
GLOVE_RECIPES = {"cyberglove": _cyberglove}


@pytest.mark.parametrize("scheme", sorted(available_backends()))
def test_every_registered_backend_passes_its_conformance_check(scheme):
    cls = backend_class(scheme)
    if issubclass(cls, HandInterface):
        recipes, check, kind = HAND_RECIPES, check_hand, "HAND_RECIPES"
    elif issubclass(cls, GloveInterface):
        recipes, check, kind = GLOVE_RECIPES, check_glove, "GLOVE_RECIPES"
    else:
        pytest.fail(f"backend {scheme!r} ({cls.__name__}) is neither a hand nor a glove: no conformance check for it")
    if scheme not in recipes:
        pytest.fail(
            f"backend {scheme!r} ({cls.__module__}:{cls.__name__}) is registered but has no conformance recipe: "
            f"add one to {kind} in tests/test_conformance.py"
        )
    with recipes[scheme]() as opener:
        check(opener)


def test_a_backend_without_a_recipe_fails(monkeypatch):
    """What the parametrised test does for a hand backend someone registers and forgets here."""
    from handio import registry

    monkeypatch.setitem(registry._runtime, "new-hand", "handio.testing:FakeHand")
    with pytest.raises(pytest.fail.Exception, match="'new-hand'.*no conformance recipe: add one to HAND_RECIPES"):
        test_every_registered_backend_passes_its_conformance_check("new-hand")


class CountingGlove(GloveInterface):
    """A glove of three sensors that answers at once; subclasses break one rule each."""

    def __init__(self) -> None:
        self.sensor_names = ("a", "b", "c")
        self._n = 0
        self._mark_open()

    def _read_sample(self, timeout: float | None) -> GloveSample:
        self._n += 1
        return GloveSample(time=0.01 * self._n, raw=np.full(3, self._n % 256, dtype=float))


def test_a_good_glove_passes():
    check_glove(CountingGlove)


class _ShortSample(CountingGlove):
    def _read_sample(self, timeout):
        sample = super()._read_sample(timeout)
        return GloveSample(time=sample.time, raw=sample.raw[:2])


class _NaNSample(CountingGlove):
    def _read_sample(self, timeout):
        sample = super()._read_sample(timeout)
        sample.raw[1] = np.nan
        return sample


class _StuckClock(CountingGlove):
    def _read_sample(self, timeout):
        sample = super()._read_sample(timeout)
        return GloveSample(time=1.0, raw=sample.raw)


class _IgnoresTimeout(CountingGlove):
    def _read_sample(self, timeout):
        time.sleep((timeout or 0.0) + 0.6)
        return super()._read_sample(timeout)


class _NoNames(CountingGlove):
    def __init__(self):
        super().__init__()
        self.sensor_names = ()


class _ReadsAfterClose(CountingGlove):
    def _check_open(self, what):
        pass


class _SecondCloseRaises(CountingGlove):
    def close(self):
        if self.closed:
            raise HandOperationError("closed twice")
        super().close()


@pytest.mark.parametrize(
    "broken, match",
    [
        (_ShortSample, r"raw has shape \(2,\), the layout 3 sensors"),
        (_NaNSample, "raw is not finite"),
        (_StuckClock, "does not increase"),
        (_IgnoresTimeout, r"took .* with timeout 0\.05 s"),
        (_NoNames, "no sensor_names"),
        (_ReadsAfterClose, "read after close"),
    ],
)
@pytest.mark.slow
def test_check_glove_catches_a_broken_glove(broken, match):
    with pytest.raises(AssertionError, match=match):
        check_glove(broken, read_timeout=0.05, reads=3)


def test_check_glove_catches_a_second_close_that_raises():
    with pytest.raises(HandOperationError, match="closed twice"):
        check_glove(_SecondCloseRaises)


class _ShortState(FakeHand):
    def _read_state(self, timeout):
        state = super()._read_state(timeout)
        return dataclasses.replace(state, positions=state.positions[:-1])


class _NoLimits(FakeHand):
    def command(self, targets):
        sent = np.asarray(targets, dtype=float)
        self._write_targets(sent)  # past the safety filter
        return sent


class _AcceptsNaN(FakeHand):
    def command(self, targets):
        if isinstance(targets, np.ndarray) and np.isnan(targets).any():
            return targets
        return super().command(targets)


class _SlowRead(FakeHand):
    def _read_state(self, timeout):
        time.sleep((timeout or 0.0) + 0.6)
        return super()._read_state(timeout)


@pytest.mark.parametrize(
    "broken, match",
    [
        (_ShortState, r"state.positions has shape"),
        (_NoLimits, "outside the limits"),
        (_AcceptsNaN, "NaN target was accepted"),
        (_SlowRead, r"read took .* with timeout 0\.05 s"),
    ],
)
@pytest.mark.slow
def test_check_hand_catches_a_broken_hand(broken, match):
    with pytest.raises(AssertionError, match=match):
        check_hand(broken, read_timeout=0.05)
