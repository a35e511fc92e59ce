"""Link health (issue 30): what a trial's link went through, and a dead link named in time.

In-process (python-can's virtual bus): TCP_NODELAY by default on socketcand, the health record
(cycles, late answers with their delay, watchdog halts, motor flags) from ``stream_trial`` and
live from ``hand.link_health()``, a late hand named late at connect, a dead interface named and
its reader stopped. Across processes (``handio vcan-server`` and ``handio virtual-hand``, slow):
the README's socketcand URL counted, ``handio play`` exiting 3 with its health table on
``--drop``, ``--flag`` and a killed hand, and a killed hand and a killed server each giving their
own error within ``answer_timeout`` plus a cycle, on the project's clock.
"""

from __future__ import annotations

import itertools
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import can
import numpy as np
import pytest

from backends.shadow_can import Faults, HandFirmware, ShadowCanHand, VirtualHand
from backends.shadow_can import driver as driver_module
from backends.shadow_can.protocol import ShadowCanCodec, load_protocol
from handio.controller import MotionCommand, TrialPlan, stream_trial
from handio.errors import ConfigError, DeviceTimeout, HandInitializationError, HandOperationError
from handio.health import LinkHealth, LossLimit
from handio.registry import open_hand
from handio.testing import ReadyProcess, eventually

HANDIO = str(Path(sys.executable).parent / "handio")
ROOT = Path(__file__).resolve().parents[2]
TRIAL = "configs/trials/screw_cap_turn.yaml"
README_URL = "shadow-can://?interface=socketcand&host=127.0.0.1&port={port}&channel=can0"
"""The README's URL, as a user copies it: no tcp_tune, no answer_timeout."""

_channels = itertools.count()


# -- in-process ---------------------------------------------------------------------------------
@pytest.fixture
def rig():
    """make(faults, **hand options) -> (hand, virtual hand); all closed after."""
    opened: list = []

    def make(faults: Faults | None = None, bus: can.BusABC | None = None, **options):
        channel = f"health-test-{next(_channels)}"
        firmware = HandFirmware(bus="classic", faults=faults, seed=0)
        virtual = VirtualHand(can.Bus(interface="virtual", channel=channel), firmware).start()
        opened.append(virtual)
        if bus is not None:
            bus.inner = can.Bus(interface="virtual", channel=channel)
        hand = ShadowCanHand(bus, interface="virtual", channel=channel, bus_config="classic", **options)
        opened.append(hand)
        return hand, virtual

    yield make
    for thing in reversed(opened):
        (thing.close if isinstance(thing, ShadowCanHand) else thing.stop)()


def _read_for(hand: ShadowCanHand, seconds: float) -> None:
    """Read as stream_trial does (``read(1.0)``), every 2 ms, for ``seconds``."""
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        hand.read(1.0)
        time.sleep(0.002)


class _BreakableBus(can.BusABC):
    """A virtual bus whose receive side fails as a dead socketcand connection does."""

    def __init__(self) -> None:
        self.inner: can.BusABC | None = None
        self.broken = False
        self.recv_calls = 0
        super().__init__(channel="breakable")

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        assert self.inner is not None
        self.inner.send(msg)

    def _recv_internal(self, timeout: float | None):
        self.recv_calls += 1
        if self.broken:
            raise can.CanOperationError("Failed to receive") from ConnectionResetError(104, "Connection reset by peer")
        assert self.inner is not None
        return self.inner.recv(timeout), False

    def shutdown(self) -> None:
        super().shutdown()
        if self.inner is not None:
            self.inner.shutdown()


@pytest.mark.slow
def test_socketcand_gets_tcp_nodelay_by_default(monkeypatch):
    # Without TCP_NODELAY the README's URL lost 76 % of cycles (issue 30).
    seen: list[dict] = []

    def fake_bus(**kwargs):
        seen.append(kwargs)
        raise can.CanError("no server in this test")

    monkeypatch.setattr(driver_module.can, "Bus", fake_bus)
    with pytest.raises(HandInitializationError):
        open_hand(README_URL.format(port=29536))
    assert seen[-1]["tcp_tune"] is True
    with pytest.raises(HandInitializationError):
        open_hand(README_URL.format(port=29536) + "&tcp_tune=0")  # an explicit choice stands
    assert seen[-1]["tcp_tune"] is False
    with pytest.raises(HandInitializationError):
        open_hand("shadow-can://?interface=virtual&channel=x")
    assert "tcp_tune" not in seen[-1]


@pytest.mark.slow
def test_stream_trial_returns_the_trials_health(rig):
    hand, _ = rig()
    plan = TrialPlan(frames=10, rate_hz=50.0, motions=(MotionCommand(finger="FF", start=0.0, delta={"FFJ3": 0.1}),))
    record = stream_trial(hand, plan)
    health = record.health
    assert isinstance(health, LinkHealth)
    # The window starts with the trial: about 0.2 s at 250 Hz, not the cycles since open.
    assert 0 < health.cycles_sent < 0.2 * 250 * 3
    assert health.cause is None and health.watchdog_halts == 0 and not health.motor_flags
    assert health.faults(LossLimit.parse("50%")) == []


def test_hands_without_a_link_have_no_health():
    with open_hand("fake://") as hand:
        plan = TrialPlan(frames=3, rate_hz=100.0, motions=(MotionCommand(finger="FF", start=0.0),))
        assert hand.link_health() is None and stream_trial(hand, plan).health is None


def test_a_motor_flag_is_in_the_health_by_joint(rig):
    hand, _ = rig(Faults(flags={3: 0x2000}))  # an H-bridge fault on motor slot 3
    hand.command(np.zeros(20))
    actuator = hand.spec.actuator_names[hand.spec.actuator_index(hand.protocol.motor_map[3])]
    assert eventually(lambda: hand.link_health().motor_flags.get(actuator) == ("hbridge_fault",))
    health = hand.link_health()
    assert set(health.motor_flags) == {actuator}
    assert any("hbridge_fault" in f for f in health.faults())
    assert health.faults(allow_flags=True) == [] or all("motor flags" not in f for f in health.faults(allow_flags=True))


def test_an_outage_while_commanding_counts_watchdog_halts(rig):
    hand, virtual = rig()
    goal = np.zeros(20)
    hand.command(goal)
    assert eventually(lambda: not any(f.endswith(":halted") for f in hand.read().flags))  # running
    hand.link_health(reset=True)
    virtual.firmware.faults.silent = True
    assert eventually(lambda: hand.link.comm_lost)
    # The host stopped demanding on the lost link: every motor's 20 ms watchdog runs out.
    assert eventually(lambda: virtual.firmware.halted_mask() == (1 << 20) - 1)
    virtual.firmware.faults.silent = False
    assert eventually(lambda: hand.link_health().watchdog_halts == 20), hand.link_health()
    health = hand.link_health()
    assert health.link_losses == 1 and health.longest_gap_s > hand.answer_timeout
    assert "20 watchdog halt(s)" in health.faults() and "watchdog halts  20" in health.table()
    # Halts after the host let go on purpose (limp, close) are no fault.
    hand.command(goal)
    assert eventually(lambda: virtual.firmware.halted_mask() == 0)
    hand.link_health(reset=True)
    hand._go_limp()
    assert eventually(lambda: virtual.firmware.halted_mask() == (1 << 20) - 1)
    assert eventually(lambda: hand.last_state.flags.count("rh_FFJ3:halted") == 1)
    assert hand.link_health().watchdog_halts == 0


@pytest.mark.slow
def test_late_answers_are_reported_late_with_their_delay(rig):
    hand, virtual = rig()
    hand.command(np.zeros(20))
    hand.read()
    hand.link_health(reset=True)
    virtual.firmware.faults.delay = 0.08
    # The first error comes answer_timeout after the last answer, when nothing is known to be
    # late yet; once the late answers arrive, the cause says so, with their delay.
    with pytest.raises(DeviceTimeout, match=r"hand silent for|hand answers late"):
        _read_for(hand, 2.0)
    assert eventually(lambda: hand.link_health().late > 0)
    with pytest.raises(DeviceTimeout, match=r"no answer from the hand: hand answers late: \d+ ms after the command"):
        hand.read(1.0)
    health = hand.link_health()
    assert health.max_late_s >= 0.08 and health.cause.startswith("hand answers late")


@pytest.mark.slow
def test_a_late_hand_at_connect_is_named_late_not_silent(rig):
    with pytest.raises(HandInitializationError, match=r"answers late: up to \d+ ms after each command") as info:
        rig(Faults(delay=0.06))
    assert "did not answer" not in str(info.value)
    delay_ms = int(re.search(r"up to (\d+) ms", str(info.value)).group(1))
    assert delay_ms >= 60


def test_a_dead_connection_is_named_and_the_reader_stops(rig):
    bus = _BreakableBus()
    hand, _ = rig(bus=bus)
    hand.command(np.zeros(20))
    hand.read()
    bus.broken = True
    with pytest.raises(HandOperationError, match="server gone: connection reset by peer"):
        _read_for(hand, 2.0)
    # No spinning on the dead socket: the reader thread ends, and the next command says why.
    assert eventually(lambda: not hand._reader.is_alive()) and eventually(lambda: not hand._cycler.is_alive())
    calls = bus.recv_calls
    with pytest.raises(HandOperationError, match="server gone"):
        hand.command(np.zeros(20))
    assert bus.recv_calls == calls
    assert hand.link_health().cause == "server gone: connection reset by peer"


def test_bus_off_is_named(rig):
    hand, virtual = rig()
    hand.command(np.zeros(20))
    hand.read()
    # A controller that went bus-off reports it in an error frame (SocketCAN's CAN_ERR_BUSOFF)
    # and carries nothing more.
    noise = can.Bus(interface="virtual", channel=virtual.bus.channel_info.rsplit(" ", 1)[-1])
    try:
        virtual.firmware.faults.silent = True

        def says_bus_off() -> bool:
            noise.send(can.Message(arbitration_id=0x40, is_error_frame=True, data=bytes(8)))
            try:
                hand.read(0.0)
            except DeviceTimeout as exc:
                return "no answer from the hand: bus-off" in str(exc)
            return False

        assert eventually(says_bus_off)
    finally:
        noise.shutdown()


@pytest.mark.parametrize(
    ("text", "allowed"), [("0.1%", 1.0), ("5", 5.0), ("0", 0.0), ("100%", 1000.0), (" 2.5% ", 25.0)]
)
def test_loss_limit_is_a_count_or_a_share(text, allowed):
    assert LossLimit.parse(text).count(1000) == allowed


@pytest.mark.parametrize("text", ["", "-1", "1.5", "101%", "x%", "%"])
def test_a_bad_loss_limit_is_refused(text):
    with pytest.raises(ConfigError, match="a count of cycles"):
        LossLimit.parse(text)


def test_faults_follow_the_thresholds():
    health = LinkHealth(cycles_sent=1000, lost=2, late=1)
    assert health.faults() == ["3 of 1000 cycles lost or late (limit 0.1 %)"]
    assert health.faults(LossLimit.parse("3")) == []
    halted = LinkHealth(cycles_sent=1000, watchdog_halts=4)
    assert halted.faults() == ["4 watchdog halt(s)"] and halted.faults(allow_halts=True) == []


# -- across processes ---------------------------------------------------------------------------


def _Process(*args: str, timeout: float = 60.0) -> ReadyProcess:  # noqa: N802 - reads as the class it was
    return ReadyProcess(*args, timeout=timeout, cwd=str(ROOT))


@pytest.fixture
def bench():
    """start(*virtual-hand args) -> (port, hand process, server process), all stopped after."""
    started: list[ReadyProcess] = []

    def start(*extra: str):
        server = _Process("vcan-server", "--port", "0")
        started.append(server)
        port = int(server.ready.rsplit(":", 1)[1])
        hand = _Process("virtual-hand", "--interface", "socketcand", "--port", str(port), "--channel", "can0", *extra)
        started.append(hand)
        return port, hand, server

    yield start
    for process in reversed(started):
        process.stop()


def _play(port: int, *options: str, url_extra: str = "") -> subprocess.CompletedProcess:
    return subprocess.run(
        [HANDIO, "play", TRIAL, "--hand", README_URL.format(port=port) + url_extra, *options],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )


def _lost(stdout: str) -> tuple[int, int]:
    sent = int(re.search(r"cycles sent +(\d+)", stdout).group(1))
    return int(re.search(r"lost +(\d+) \(", stdout).group(1)), sent


@pytest.mark.slow
@pytest.mark.xfail(
    strict=False,
    reason="issue 30, open: on a 2-core machine the README's 250 Hz socketcand link (three Python "
    "processes) sometimes loses more than 0.1 % of its cycles (38 of 1,246 in one CI run, none in another)",
)
def test_the_readme_url_plays_a_trial_within_the_documented_loss_limit(bench):
    # Counted, not timed. The README's command exactly (docs/hardware.md: exit 3 when more than
    # the default --max-lost 0.1% of cycles were lost or late): it must exit 0. A machine with
    # more runnable processes than cores cannot keep three 250 Hz Python processes on time; there
    # the figures are reported, not judged.
    port, _, _ = bench()
    load_before = os.getloadavg()[0]
    result = _play(port)
    assert "link health:" in result.stdout, result.stderr
    lost, sent = _lost(result.stdout)
    not_sent = sum(int(n) for n in re.findall(r"(\d+) (?:slots skipped|held)", result.stdout))
    assert sent + not_sent > 1000  # the trial's seconds at 250 Hz: every slot accounted for
    overloaded = max(load_before, os.getloadavg()[0]) >= (os.cpu_count() or 1)
    if overloaded and result.returncode != 0:
        pytest.skip(f"load average {load_before:.1f} on {os.cpu_count()} cores: {lost} of {sent} cycles lost")
    assert result.returncode == 0, (result.stdout, result.stderr)
    assert lost <= 0.001 * sent, result.stdout


@pytest.mark.slow
@pytest.mark.parametrize(
    ("fault", "expect"),
    [(("--drop", "0.05"), r"cycles lost or late|link lost"), (("--flag", "3:0x2000"), r"hbridge_fault")],
)
def test_play_exits_3_on_a_faulty_link_with_the_health_table(bench, fault, expect):
    port, _, _ = bench(*fault)
    result = _play(port)
    assert result.returncode == 3, (result.stdout, result.stderr)
    assert "link health:" in result.stdout and "cycles sent" in result.stdout
    assert re.search(expect, result.stderr), result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.slow
def test_play_exits_3_when_the_hand_is_killed_mid_trial(bench):
    port, hand, _ = bench()
    play = subprocess.Popen(
        [HANDIO, "play", TRIAL, "--hand", README_URL.format(port=port)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    sniffer = can.Bus(interface="socketcand", host="127.0.0.1", port=port, channel="can0", tcp_tune=True)
    try:
        codec = ShadowCanCodec(load_protocol().bus("classic"))

        # The trial has started once the host demands positions (the close frame's Demand).
        def demanding() -> bool:
            seen = False  # every frame that came, not one per poll: the bus carries ~1,500 a second
            while (msg := sniffer.recv(0)) is not None:
                if msg.arbitration_id == codec.command_close_id:
                    seen = int(codec.decode(msg)[1]["Demand"]) == 1
            return seen

        assert eventually(demanding, timeout=60)
        hand.proc.kill()
        stdout, stderr = play.communicate(timeout=60)
    finally:
        sniffer.shutdown()
        if play.poll() is None:
            play.kill()
            play.communicate()
    assert play.returncode == 3, (stdout, stderr)
    assert "link health:" in stdout and re.search(r"link down +hand silent for", stdout), (stdout, stderr)
    assert "no answer from the hand: hand silent for" in stderr and "Traceback" not in stderr, stderr


def _host(port: int) -> ShadowCanHand:
    return open_hand(README_URL.format(port=port))  # type: ignore[return-value]


def _time_to_error(host: ShadowCanHand, kill, error: type[Exception], match: str) -> float:
    """Seconds on the host's clock from the last answer to the error that kill() causes."""
    host.command(np.zeros(20))
    host.read()
    kill()
    last_answer = host.clock.now()
    with pytest.raises(error, match=match):
        while host.clock.now() - last_answer < 2.0:
            last_answer = host.read(1.0).time  # the send time of the newest answered cycle
            host.command(np.zeros(20))
            time.sleep(0.002)
    return host.clock.now() - last_answer


@pytest.mark.slow
def test_a_killed_hand_and_a_killed_server_each_name_their_cause_within_the_timeout(bench):
    port, hand, server = bench()
    host = _host(port)
    try:
        took = _time_to_error(
            host, hand.proc.kill, DeviceTimeout, r"no answer from the hand: hand silent for 0\.0\d+ s"
        )
        period = 1.0 / host.rate_hz
        # answer_timeout plus a cycle, plus what a loaded machine adds to a thread's wake-up.
        assert took <= host.answer_timeout + period + 0.15, took
    finally:
        host.close()

    port, hand, server = bench()
    host = _host(port)
    try:
        took = _time_to_error(host, server.proc.kill, HandOperationError, r"link lost: server gone")
        assert took <= host.answer_timeout + 1.0 / host.rate_hz + 0.15, took
        # Not "no answer from the hand", and nothing left spinning on the dead socket.
        assert eventually(lambda: not host._reader.is_alive())
    finally:
        host.close()
