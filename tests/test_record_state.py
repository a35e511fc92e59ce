"""A recording's tactile streams reach ``handio gist state``: record with the emulators, extract.

The glove emulator replays a synthetic screw-cap demonstration; emulated BioTacs (the SPI
emulator of :mod:`backends.biotac.model` behind :class:`~backends.biotac.BiotacTactile`) press
the first finger during a window of the recording. ``gist extract`` on the MCAP gives the
action gist; ``gist state`` on the same MCAP then reads the contact levels, through the one
resampling rule of :mod:`gist.sync`, into contact criteria of the stages.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
import yaml

from backends.biotac import BiotacTactile, EmulatedSpi, SpiBiotacSource
from backends.cyberglove import GloveEmulator
from gist.action import FINGERS
from gist.sync import Stream, resample, synchronise
from handio.cli import main
from handio.recording.glove_replay import load_frame_source
from handio.recording.read import read_mcap
from handio.recording.record import record
from handio.registry import register_backend

# A real pty, a recorder with its reader threads and 3.5 s of recording: the full run only.
pytestmark = pytest.mark.slow
PRESS = (1.2, 2.4)
"""Seconds after the tactile device opens during which FF is pressed."""


class EmulatedBiotacs(BiotacTactile):
    """Five emulated BioTacs (a read takes one SPI sampling frame); FF pressed with 5 N during
    :data:`PRESS`."""

    @classmethod
    def from_url(cls, url, **overrides):
        return cls()

    def __init__(self):
        self.spi = EmulatedSpi(n_sensors=len(FINGERS), seed=1)
        self._opened = time.monotonic()
        super().__init__(SpiBiotacSource(self.spi, FINGERS), tare_samples=3)

    def _read_tactile(self, timeout):
        since = time.monotonic() - self._opened
        self.spi.forces[FINGERS.index("FF")] = 5.0 if PRESS[0] <= since < PRESS[1] else 0.0
        return super()._read_tactile(timeout)


register_backend("emulated-biotac", f"{__name__}:EmulatedBiotacs")


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """An MCAP of the emulated glove and BioTacs, and the action gist of its glove stream."""
    folder = tmp_path_factory.mktemp("state")
    out = folder / "demo.mcap"
    with GloveEmulator(source=load_frame_source("synth:screw_cap")) as emu:
        record(f"cyberglove://{emu.port}?rate=100&timestamp=1", out, tactile_urls=["emulated-biotac://"], duration=3.5)
    action = folder / "demo.json"
    assert main(["gist", "extract", str(out), "--json", str(action)]) == 0
    return out, action


def test_the_recorded_contact_levels_are_state_streams_on_the_glove_time_axis(recorded):
    out, _ = recorded
    rec = read_mcap(out)
    streams = rec.state_streams()
    assert sorted(streams) == sorted(f"contact.{f}" for f in FINGERS)
    ff = streams["contact.FF"]
    assert ff.kind == "level" and ff.sensor == "emulated-biotac"
    touching = ff.times[ff.values > 0]
    # The press shows as levels above 0 for about its length, and the time axis is the
    # glove's (s since its first record), where the action gist's frame times are.
    assert touching.size and 0.5 < touching[-1] - touching[0] < 1.5
    assert 0 < touching[0] < 3.5 and np.all(streams["contact.TH"].values == 0)


def test_gist_state_reads_the_mcap_tactile_streams_into_contact_criteria(recorded, tmp_path, capsys):
    out, action = recorded
    script = tmp_path / "state.yaml"
    assert main(["gist", "state", str(out), "--action", str(action), "--out", str(script)]) == 0
    assert "contact.FF" in capsys.readouterr().out
    criteria = [c for stage in yaml.safe_load(script.read_text())["stages"] for c in stage["criteria"]]
    ff = [c for c in criteria if c.get("finger") == "FF"]
    th = [c for c in criteria if c.get("finger") == "TH"]
    # FF is pressed within the recording: some stage sees the touch begin or holds it; TH
    # is never touched.
    assert any(c.get("to") == "touch" or c.get("touching") is True for c in ff), ff
    assert th and all(c["kind"] == "contact" and c["touching"] is False for c in th), th
    assert all(c["sensor"] == "emulated-biotac" for c in ff + th)


def test_one_rule_for_contact_levels_in_gist_state_and_in_the_csv(recorded):
    out, _ = recorded
    rec = read_mcap(out)
    level = rec.topics["/tactile/0"].streams["FF.level"]
    assert isinstance(level, Stream) and level.kind == "level"
    base = np.linspace(level.times[0], level.times[-1], 997)
    held = resample(level, base)
    # Every resampled level is one the sensor reported at or before that time.
    last = np.searchsorted(level.times, base, side="right") - 1
    assert np.array_equal(held, level.values[last])
    samples = synchronise({"contact.FF": Stream(level.times, level.values, "biotac", "level")}, base)
    assert np.array_equal(samples.signal("contact.FF").values, held)
