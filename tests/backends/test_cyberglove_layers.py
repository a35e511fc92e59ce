"""The CyberGlove backend stands on the handio core alone, and its split modules keep their jobs.

A backend imports only the core (and gist's algorithms): the emulator is handed what it
replays by its caller (:func:`handio.recording.glove_replay.load_frame_source`), so that no
module of the backend reaches a handio wing or the synthetic demonstrations, even lazily.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_floors import ROOT, imports

from backends.cyberglove.protocol import TICK_HZ, Record, TimeCode
from backends.cyberglove.records import DeviceClock
from handio.recording.glove_replay import load_frame_source

# The checkout's source (CI installs the package elsewhere; the floors are read from the source).
PACKAGE = ROOT / "backends" / "cyberglove"


# The floors (a backend imports only the core and gist) are tests/test_floors.py's, for every
# backend; what is the glove's own: synthetic demonstrations are the caller's to hand in.
@pytest.mark.parametrize("path", sorted(PACKAGE.glob("*.py")), ids=lambda p: p.name)
def test_the_glove_backend_does_not_make_its_own_demonstrations(path):
    synth = sorted(m for m in imports(path) if m.startswith("gist.synth"))
    assert not synth, f"{path.name} imports {synth}"


@pytest.mark.parametrize("path", sorted(PACKAGE.glob("*.py")), ids=lambda p: p.name)
def test_no_backend_module_is_a_grab_bag(path):
    assert len(path.read_text().splitlines()) <= 500


def test_the_caller_builds_what_the_emulator_replays():
    ramp = load_frame_source("ramp")
    assert ramp.frames.shape == (1000, 22) and ramp.name == "ramp"
    demo = load_frame_source("synth:screw_cap")
    assert demo.name == "synth:screw_cap" and demo.frames.shape[1] == 22
    assert np.all((demo.frames >= 0) & (demo.frames <= 1))


def _ticks(t: int) -> Record:
    return Record(values=np.zeros(22, dtype=np.int64), ticks=t % (1 << 32))


def test_the_device_clock_unwraps_the_counter_and_counts_missed_records():
    clock = DeviceClock(fps=30)
    period = 1152  # ticks between records (T 1152 1: about 100 Hz)
    start = (1 << 32) - 2 * period
    times = []
    missed = 0
    for k in (0, 1, 2, 5, 6):  # records 3 and 4 never arrived, the counter wraps after 1
        t, gap = clock.time_of(_ticks(start + k * period), period)
        times.append(t)
        missed += gap
    assert missed == 2
    assert np.allclose(np.diff(times), np.array([1, 1, 3, 1]) * period / TICK_HZ)
    clock.restart()  # a reopened port: its first step is no gap
    assert clock.time_of(_ticks(start + 50 * period), period)[1] == 0
    assert clock.time_of(_ticks(start + 51 * period), 0) == pytest.approx(((start + 51 * period) / TICK_HZ, 0))


def test_the_device_clock_reads_glove3_time_codes():
    clock = DeviceClock(fps=30, multiplier=4, divider=2)
    records = [Record(values=np.zeros(22, dtype=np.int64), timecode=TimeCode.from_index(i, 30, 4)) for i in (0, 2, 8)]
    out = [clock.time_of(r, 0) for r in records]
    assert [gap for _, gap in out] == [0, 0, 2]  # every 2nd frame is sent: 4 and 6 are missing
    assert out[2][0] == pytest.approx(8 / 120)
