"""The host cycle's schedule: absolute slots, late cycles (more than half a period after their
slot), skipped slots after a stall instead of a burst of catch-up cycles."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from backends.shadow_can.schedule import Schedule
from handio.errors import ConfigError

P = 0.001


def test_a_punctual_loop_runs_every_slot_once():
    schedule = Schedule(P, origin=10.0)
    ran = []
    for _ in range(50):
        slot = schedule.next_slot(10.0 + len(ran) * P - 1e-4)  # awake just before the slot
        schedule.begin(slot, slot.at)
        ran.append(slot.index)
    assert ran == list(range(50))
    assert (schedule.started, schedule.late, schedule.skipped) == (50, 0, 0)
    assert max(schedule.lateness) == 0.0


def test_a_cycle_more_than_half_a_period_after_its_slot_is_late():
    schedule = Schedule(P, origin=0.0)
    slot = schedule.next_slot(0.0)
    assert schedule.begin(slot, 0.0004) == pytest.approx(0.0004)
    slot = schedule.next_slot(0.0004)
    assert slot.index == 1
    schedule.begin(slot, 0.0016)  # 0.6 ms after slot 1: late, but slot 2 has not begun yet
    assert (schedule.late, schedule.skipped) == (1, 0)


def test_a_stall_skips_the_slots_it_covered_and_never_bursts():
    schedule = Schedule(P, origin=0.0)
    schedule.begin(schedule.next_slot(0.0), 0.0)
    # Woken 5.3 ms later: slots 1..4 passed, slot 5 began 0.3 ms ago; it runs, once.
    slot = schedule.next_slot(0.0053)
    assert slot.index == 5
    schedule.begin(slot, 0.0053)
    assert schedule.skipped == 4
    assert schedule.late == 0  # 0.3 ms after its own slot
    nxt = schedule.next_slot(0.0054)
    assert nxt.index == 6 and nxt.at == pytest.approx(0.006)  # wait for it: no back-to-back send


def test_begin_refuses_a_slot_that_already_ran():
    schedule = Schedule(P, origin=0.0)
    slot = schedule.next_slot(0.0)
    schedule.begin(slot, 0.0)
    with pytest.raises(ConfigError, match="not the next one"):
        schedule.begin(slot, 0.0001)


@pytest.mark.parametrize("period", [0.0, -1.0, float("inf"), float("nan")])
def test_a_period_must_be_positive_and_finite(period):
    with pytest.raises(ConfigError, match="period"):
        Schedule(period, origin=0.0)


@given(st.lists(st.floats(0.0, 0.02, allow_nan=False), min_size=1, max_size=200))
def test_every_slot_is_started_or_skipped_exactly_once(wakeups):
    """Whatever the wake-up delays, slots are neither lost from the count nor run twice."""
    schedule = Schedule(P, origin=0.0)
    now = 0.0
    ran = []
    for delay in wakeups:
        slot = schedule.next_slot(now)
        now = max(now, slot.at) + delay  # sleep until the slot, wake up ``delay`` late
        schedule.begin(slot, now)
        ran.append(slot.index)
    assert ran == sorted(set(ran))
    assert schedule.started + schedule.skipped == ran[-1] + 1
    assert schedule.late == sum(1 for d in schedule.lateness if d > P / 2)
    # A started cycle is never a full period behind its slot at the moment it was chosen.
    assert all(d >= 0 for d in schedule.lateness)
