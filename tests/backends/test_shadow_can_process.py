"""Across real process boundaries: the loopback vcan server and the virtual hand each run as
their own process (the installed ``handio vcan-server`` and ``handio virtual-hand``); the
host driver in this process reaches them through python-can's
own socketcand client.

* the same scripted trajectory ends in the same joint state on the virtual hand (first-order,
  and with MuJoCo behind it) as on MuJoCo directly; ``--place-after`` is a MuJoCo option and
  the ``ready`` line says it;
* with 5 % of frames dropped the host counts lost cycles, and no target outside the limits is
  ever on the bus (a third client listens) or reaches the hand (the hand's own count);
* a killed virtual hand makes reads time out within ``answer_timeout`` and a cycle (on the
  host's clock), and the state says so;
* when commands stop, the hand's motor watchdog halts every motor 20 ms after its last demand
  on the hand's clock.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import can
import numpy as np
import pytest
from link_faults import error_after

from backends.shadow_can import ShadowCanHand
from handio.errors import DeviceTimeout
from handio.safety import SafetyConfig
from handio.testing import ReadyProcess, eventually
from handio.types import WatchdogState

HANDIO = str(Path(sys.executable).parent / "handio")  # the installed console script

ROOT = Path(__file__).resolve().parents[2]
GOAL = np.array([0, 0, 0.3, 0.3, 0, 0, 0.2, 0, 0.1, 0.2, 0, 0.1, 0.2, 0, 0.1, 0.2, 0.1, 0, 0.1, 0.2])
"""An open hand, clear of the cylinder the MuJoCo scene starts grasping (actuator order, rad)."""


def _Process(*args: str, timeout: float = 30.0) -> ReadyProcess:  # noqa: N802 - reads as the class it was
    return ReadyProcess(*args, timeout=timeout, cwd=str(ROOT))


@pytest.fixture
def bench(tmp_path):
    """start_hand(*extra args) -> (host hand, hand process, report path), on a fresh server."""
    server = _Process("vcan-server", "--port", "0")
    port = int(server.ready.rsplit(":", 1)[1])
    started: list[ReadyProcess] = []
    hosts: list[ShadowCanHand] = []

    def start_hand(*extra: str, safety: SafetyConfig | None = None):
        report = tmp_path / f"hand{len(started)}.json"
        hand_process = _Process(
            "virtual-hand",
            "--interface",
            "socketcand",
            "--port",
            str(port),
            "--channel",
            "can0",
            "--report",
            str(report),
            *extra,
            timeout=60,
        )
        started.append(hand_process)
        host = ShadowCanHand(
            interface="socketcand",
            channel="can0",
            bus_options={"host": "127.0.0.1", "port": port, "tcp_tune": True},
            safety=safety,
            answer_timeout=0.05,
        )
        hosts.append(host)
        return host, hand_process, report

    start_hand.port = port
    yield start_hand
    for host in hosts:
        host.close()
    for process in started:
        process.stop()
    server.stop()


def _run_trajectory(command, now, sleep_until, start: np.ndarray, rate: float = 50.0) -> None:
    """Ramp from ``start`` to GOAL over 1 s, then hold it for 1 s, commanding at ``rate``."""
    for k in range(1, int(2.0 * rate) + 1):
        t = k / rate
        command(start + (GOAL - start) * min(t, 1.0))
        sleep_until(t)


def _on_mujoco() -> np.ndarray:
    from backends.mujoco import MujocoHand

    with MujocoHand("cylinder") as sim:
        start = sim.spec.actuator_positions(sim.read().positions)
        _run_trajectory(sim.command, sim.clock.now, sim.clock.sleep_until, start)
        return sim.read().positions


def _on_can(host: ShadowCanHand) -> np.ndarray:
    start = host.spec.actuator_positions(host.read().positions)
    t0 = time.perf_counter()
    _run_trajectory(host.command, None, lambda t: time.sleep(max(0.0, t0 + t - time.perf_counter())), start)
    # The state of a cycle sent after the last command (a HandState's time is its cycle's send
    # time), whatever the link's latency: MuJoCo's reference is read at the same instant.
    done = host.clock.now()
    assert eventually(lambda: host.read(1.0).time > done)
    return host.read().positions


@pytest.mark.slow
@pytest.mark.parametrize("plant", ["first-order", "mujoco"])
def test_same_trajectory_same_final_state_as_mujoco(bench, plant):
    # The trajectory starts at once: the object is in the hand from the first command image.
    placement = ("--place-after", "0") if plant == "mujoco" else ()
    host, process, _ = bench("--plant", plant, "--scene", "cylinder", *placement)
    assert ("place_after=0s" in process.ready) == (plant == "mujoco")
    np.testing.assert_allclose(_on_can(host), _on_mujoco(), atol=0.01)
    assert host.link.cycles_complete > 0 and host.link.protocol_errors == 0


@pytest.mark.slow
def test_place_after_needs_a_plant_with_an_object():
    result = subprocess.run(
        [HANDIO, "virtual-hand", "--place-after", "1"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert result.returncode == 2
    assert "--place-after 1.0: the first-order plant holds no object" in result.stderr


@pytest.mark.slow
def test_dropped_frames_lost_cycles_and_limits(bench):
    host, hand_process, report = bench("--drop", "0.05", "--seed", "7")
    sniffer = can.Bus(interface="socketcand", host="127.0.0.1", port=bench.port, channel="can0")
    try:
        huge = np.where(np.arange(20) % 2, 50.0, -50.0)
        end = time.perf_counter() + 1.5
        while time.perf_counter() < end:
            host.command(huge)
            time.sleep(0.01)
        link = host.link
        assert link.lost_cycles > 0.1 * link.cycles_sent, link
        checked = 0
        while (msg := sniffer.recv(0)) is not None:
            if msg.arbitration_id in host.codec.target_ids:
                for name, value in host.codec.decode(msg)[1].items():
                    a = host.spec.actuator_index(host.protocol.motor_map[int(name[5:])])
                    assert host.spec.actuator_lower[a] - 1e-4 <= value <= host.spec.actuator_upper[a] + 1e-4
                    checked += 1
        assert checked > 2000
    finally:
        sniffer.shutdown()
    host.close()
    assert hand_process.stop() == 0
    stats = json.loads(report.read_text())["stats"]
    assert stats["demands_outside_limits"] == 0 and stats["frames_dropped"] > 0


@pytest.mark.slow
def test_killed_hand_times_out_within_answer_timeout_and_a_cycle(bench):
    host, hand_process, _ = bench()
    host.command(np.zeros(20))
    # A loaded machine may already have had a short outage; this one must count once.
    before = host.link.timeouts
    exc, took = error_after(host, hand_process.proc.kill)
    assert isinstance(exc, DeviceTimeout) and "no answer from the hand" in str(exc), exc
    assert took <= host.answer_timeout + 1.0 / host.rate_hz + 0.15, took
    # read() times out on the answer's age; the cycle thread flags the link at its next cycle
    assert eventually(lambda: host.link.comm_lost) and host.link.timeouts == before + 1
    assert "comm_lost" in host.last_state.flags


@pytest.mark.slow
def test_watchdog_halts_motors_20_ms_after_commands_stop(bench):
    host, hand_process, report = bench(safety=SafetyConfig(watchdog_timeout=0.1, watchdog_action="limp"))
    mid = (host.spec.actuator_lower + host.spec.actuator_upper) / 2
    for _ in range(20):
        host.command(mid)
        time.sleep(0.02)
    # commands stopped: the host watchdog after 0.1 s, then the motors' own 20 ms
    assert eventually(lambda: host.read().watchdog is WatchdogState.LIMP)
    assert eventually(lambda: sum(f.endswith(":halted") for f in host.read().flags) == 20)
    host.close()
    assert hand_process.stop() == 0
    data = json.loads(report.read_text())
    waited = np.array(data["halted_at"]) - np.array(data["last_demand"])
    np.testing.assert_allclose(waited, 0.020, atol=1e-9)
