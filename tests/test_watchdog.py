import time

import numpy as np
import pytest

from handio.errors import DeviceTimeout, HandOperationError
from handio.safety import SafetyConfig
from handio.testing import FakeHand, check_hand, eventually
from handio.types import WatchdogState

TIMEOUT = 0.1


def sim_fake_hand(action: str) -> FakeHand:
    return FakeHand.simulated(safety=SafetyConfig(watchdog_timeout=TIMEOUT, watchdog_action=action))


@pytest.mark.parametrize("action, expected", [("hold", WatchdogState.HOLDING), ("limp", WatchdogState.LIMP)])
def test_watchdog_acts_exactly_at_its_timeout_on_the_sim_clock(action, expected):
    with sim_fake_hand(action) as hand:
        hand.command(np.zeros(hand.spec.n_actuators))
        sent_at = hand.clock.now()
        hand.clock.sleep_until(sent_at + TIMEOUT)
        assert hand.read().watchdog is WatchdogState.ACTIVE
        hand.clock.sleep_until(sent_at + TIMEOUT + 0.002)
        assert hand.read().watchdog is expected
        # A new command brings the hand back.
        hand.command(np.zeros(hand.spec.n_actuators))
        assert hand.read().watchdog is WatchdogState.ACTIVE


def test_limp_hand_stops_following_and_hold_keeps_the_last_safe_targets():
    with sim_fake_hand("limp") as hand:
        target = np.clip(np.full(hand.spec.n_actuators, 0.3), hand.spec.actuator_lower, hand.spec.actuator_upper)
        hand.command(target)
        hand.clock.sleep_until(hand.clock.now() + 0.5)
        state = hand.read()
        assert state.watchdog is WatchdogState.LIMP
        frozen = state.positions.copy()
        hand.clock.sleep_until(hand.clock.now() + 0.5)
        np.testing.assert_array_equal(hand.read().positions, frozen)
    with sim_fake_hand("hold") as hand:
        sent = hand.command(target)
        hand.clock.sleep_until(hand.clock.now() + 0.5)
        state = hand.read()
        assert state.watchdog is WatchdogState.HOLDING
        np.testing.assert_array_equal(state.targets, sent)


class _StampedFakeHand(FakeHand):
    """A FakeHand that notes, on its own clock, when the watchdog switched it off."""

    limp_at: float | None = None

    def _go_limp(self) -> None:
        self.limp_at = self.clock.now()
        super()._go_limp()


def test_watchdog_thread_acts_on_a_wall_clock_hand_without_any_read():
    # FakeHand.limp is set by the watchdog's _go_limp; nothing here reads the hand, so only
    # the background thread can have acted. Not before its timeout (a lower bound any machine
    # meets), and eventually (however late a loaded machine wakes the thread).
    config = SafetyConfig(watchdog_timeout=TIMEOUT, watchdog_action="limp")
    with _StampedFakeHand(safety=config) as hand:
        before = hand.clock.now()
        hand.command(np.zeros(hand.spec.n_actuators))
        assert eventually(lambda: hand.limp), "watchdog thread did not act"
        assert hand.limp_at is not None and hand.limp_at - before >= TIMEOUT, "watchdog acted before its timeout"
        assert hand.read().watchdog is WatchdogState.LIMP


def test_stalled_hand_raises_a_timeout_within_the_given_time():
    with FakeHand(stalled=True) as hand:
        began = time.perf_counter()
        with pytest.raises(DeviceTimeout, match="no state within 0.05 s"):
            hand.read(timeout=0.05)
        assert time.perf_counter() - began < 1.0


def test_fake_hand_passes_the_conformance_suite():
    check_hand(lambda: FakeHand())


def test_conformance_suite_catches_a_hand_that_ignores_close():
    class Leaky(FakeHand):
        def _check_open(self, what):
            pass

    with pytest.raises(AssertionError, match="after close"):
        check_hand(lambda: Leaky())


def test_calls_after_close_name_the_call():
    hand = FakeHand()
    hand.close()
    hand.close()
    with pytest.raises(HandOperationError, match=r"FakeHand.read\(\) called after close"):
        hand.read()


@pytest.mark.filterwarnings("ignore:FakeHand was not closed:ResourceWarning")
@pytest.mark.slow
def test_a_hand_never_closed_is_not_kept_alive_by_its_watchdog_thread():
    import gc
    import weakref

    from handio.testing import eventually

    hand = FakeHand(safety=SafetyConfig(watchdog_timeout=TIMEOUT))
    thread = hand._watchdog_thread
    assert thread is not None and thread.is_alive()
    gone = weakref.ref(hand)
    del hand
    gc.collect()
    assert eventually(lambda: gc.collect() >= 0 and gone() is None and not thread.is_alive()), (
        "the watchdog thread kept the hand alive"
    )
