"""handio.cli.runs: what record, calibrate and teleop share around their job."""

from __future__ import annotations

import os
import signal

import pytest

from handio.cli.runs import report_failure, stop_on_signals
from handio.errors import ConfigError, DeviceTimeout
from handio.testing import eventually


def test_a_signal_sets_the_stop_event_and_the_handlers_come_back() -> None:
    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    with stop_on_signals() as stop:
        os.kill(os.getpid(), signal.SIGTERM)
        assert eventually(stop.is_set, timeout=5.0)
    assert {s: signal.getsignal(s) for s in before} == before


@pytest.mark.parametrize(("exc", "code"), [(ConfigError("bad --cal"), 2), (DeviceTimeout("glove silent"), 3)])
def test_a_failure_is_one_line_after_the_status_line_with_its_exit_status(capsys, exc, code) -> None:
    assert report_failure("teleop", exc) == code
    assert capsys.readouterr().err == f"\nhandio teleop: {exc}\n"
