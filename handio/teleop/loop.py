"""``handio teleop``: glove -> calibration -> map -> safety filter -> hand, live, at the glove's rate.

One loop, paced by the glove (each record is read, mapped and sent before the next is read):

1. a raw record from any :class:`~handio.interface.GloveInterface`;
2. calibrated angles, rad (:class:`~backends.cyberglove.calibration.GloveCalibration`);
3. actuator targets through the glove-to-hand map (:mod:`backends.cyberglove.handmap`, the
   same rules the learner's initialisation reads);
4. :meth:`HandInterface.command <handio.interface.HandInterface.command>`, whose safety filter
   clamps to the limits and slew-limits every target; a record whose targets are not finite is
   never sent (the hand keeps its last safe targets) and counts as ``rejected``.

A simulated hand (a :class:`~handio.clock.SimClock`) is stepped to the wall time since start
after each command, so the simulation keeps real time with the glove.

**Stopping safely.** Ctrl-C (SIGINT/SIGTERM), ``duration``, a glove fault (no record for
``glove_timeout`` s, or a port that vanished for good) and a link fault (the hand stops
answering) all end the same way: **hold** (the last safe targets are sent again for
``hold_s`` seconds, so the hand stays where it was rather than its watchdog acting), then
**release** (the hand is closed: a Shadow hand's motors stop on their own watchdog, 20 ms after
the last demand). On a link fault nothing can be sent, so the hold is the hand's own watchdog.
A glove or link fault raises :class:`~handio.errors.HandOperationError` after the stop, naming
the fault; the CLI exits 3 with it.

**Recording** (``record=``): one MCAP file with the glove's raw records (``/glove/raw``, as
``handio record`` writes them, so ``gist extract`` reads it), the targets
(``/hand/targets``: wanted and sent, rad, actuator order) and the hand's state
(``/hand/state``), every message stamped with host time (s since the epoch): one clock.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from backends.cyberglove.calibration import GloveCalibration
from backends.cyberglove.handmap import GLOVE_ROWS, HAND_COLUMNS, GloveToHandMap
from handio.clock import SimClock
from handio.errors import ConfigError, DeviceTimeout, HandIOError, HandOperationError, ProtocolError
from handio.interface import GloveInterface, HandInterface
from handio.recording.record import McapRecorder
from handio.types import HandState

TARGETS_TOPIC = "/hand/targets"
STATE_TOPIC = "/hand/state"

_TARGETS_SCHEMA = {
    "title": "handio.HandTargets",
    "description": "What teleoperation asked of the hand for one glove record, and what it sent.",
    "type": "object",
    "properties": {
        "host_time": {"type": "number", "description": "host time of the command, s since the epoch"},
        "glove_seq": {"type": "integer", "description": "the glove record it came from"},
        "glove_time": {"type": "number", "description": "that record's host receive time, s"},
        "wanted": {"type": "array", "items": {"type": "number"}, "description": "rad, actuator order"},
        "sent": {"type": "array", "items": {"type": "number"}, "description": "rad, after the safety filter"},
    },
    "required": ["host_time", "wanted", "sent"],
}
_STATE_SCHEMA = {
    "title": "handio.HandState",
    "description": "The hand's state as read after a command.",
    "type": "object",
    "properties": {
        "host_time": {"type": "number", "description": "host time of the read, s since the epoch"},
        "hand_time": {"type": "number", "description": "the hand's own clock, s"},
        "positions": {"type": "array", "items": {"type": "number"}, "description": "rad, joint order"},
        "velocities": {"type": "array", "items": {"type": "number"}},
        "efforts": {"type": "array", "items": {"type": "number"}},
        "watchdog": {"type": "string"},
        "lost_cycles": {"type": "integer"},
        "errors": {"type": "integer"},
    },
    "required": ["host_time", "positions"],
}


class TeleopRecorder(McapRecorder):
    """:class:`~handio.recording.record.McapRecorder` with the hand's two channels added."""

    def add_hand(self, actuator_names: list[str], joint_names: list[str], url: str = "") -> tuple[int, int]:
        """Register ``/hand/targets`` and ``/hand/state``; returns their ids."""
        import json

        targets = self.add_channel(TARGETS_TOPIC, _TARGETS_SCHEMA, actuator_names=json.dumps(actuator_names), url=url)
        state = self.add_channel(STATE_TOPIC, _STATE_SCHEMA, joint_names=json.dumps(joint_names), url=url)
        return targets, state

    def write_state(self, channel: int, host_time: float, state: HandState) -> None:
        """Add one hand state stamped ``host_time``."""
        self.write(
            channel,
            host_time,
            {
                "host_time": host_time,
                "hand_time": float(state.time),
                "positions": [float(v) for v in state.positions],
                "velocities": [float(v) for v in state.velocities],
                "efforts": [float(v) for v in state.efforts],
                "watchdog": state.watchdog.value,
                "lost_cycles": int(state.lost_cycles),
                "errors": int(state.errors),
            },
        )


@dataclass
class TeleopSummary:
    """What a teleoperation run did.

    Attributes:
        records: glove records read.
        commanded: records whose targets were sent.
        rejected: records with non-finite targets, not sent.
        limited: target values the safety filter changed (clamped or slew-limited), summed.
        glove_errors: protocol errors (``e s``) the glove reported; each drops one record.
        glove_lost: records the glove's driver counts as lost (``stats.lost``).
        elapsed: s from the first record to the stop.
        latency_ms: per commanded record, glove receive -> command returned, ms.
        stop_reason: ``duration``, ``interrupted``, ``glove fault`` or ``link fault``.
        fault: the fault's message, or empty.
        last_sent: the last safe targets, rad, actuator order (None before any).
    """

    records: int = 0
    commanded: int = 0
    rejected: int = 0
    limited: int = 0
    glove_errors: int = 0
    glove_lost: int = 0
    elapsed: float = 0.0
    latency_ms: list[float] = field(default_factory=list)
    stop_reason: str = ""
    fault: str = ""
    last_sent: np.ndarray | None = None

    @property
    def rate(self) -> float:
        """Mean glove rate, Hz."""
        return self.records / self.elapsed if self.elapsed > 0 else 0.0


def hand_map_row(sensor: str) -> int:
    """The map row of a glove sensor.

    Raises:
        ConfigError: a sensor that is not a row of the glove-to-hand map.
    """
    if sensor not in GLOVE_ROWS:
        raise ConfigError(f"glove sensor {sensor!r} is not a row of the glove-to-hand map")
    return GLOVE_ROWS.index(sensor)


def _link_text(hand: HandInterface, state: HandState | None) -> str:
    if state is None:
        return "no state"
    health = "ok" if state.watchdog.value == "active" else state.watchdog.value
    return f"{health}, lost {state.lost_cycles}, errors {state.errors}"


def status_line(summary: TeleopSummary, rate: float, limited: list[str], link: str) -> str:
    """The live status line: rate, latency, limited joints, link health."""
    lat = summary.latency_ms[-200:]
    p50 = float(np.median(lat)) if lat else float("nan")
    mx = float(np.max(lat)) if lat else float("nan")
    shown = ",".join(limited[:3]) + ("..." if len(limited) > 3 else "")
    return (
        f"teleop {rate:6.1f} Hz | latency p50 {p50:5.2f} ms max {mx:6.2f} ms | "
        f"limited {len(limited):2d} {shown:<16s} | glove lost {summary.glove_lost} | link {link}"
    )


def run_teleop(
    glove: GloveInterface,
    hand: HandInterface,
    calibration: GloveCalibration,
    hand_map: GloveToHandMap,
    *,
    duration: float | None = None,
    stop: threading.Event | None = None,
    record: str | Path | None = None,
    urls: tuple[str, str] = ("", ""),
    status: TextIO | None = None,
    status_interval: float = 0.5,
    glove_timeout: float = 0.5,
    hold_s: float = 1.0,
    on_step: Callable[[], None] | None = None,
    on_command: Callable[[Any, np.ndarray], None] | None = None,
) -> TeleopSummary:
    r"""Drive ``hand`` from ``glove`` until ``duration``, ``stop`` or a fault; then hold, release.

    The glove and the hand are the caller's, but the hand is closed at the end (the release).

    Args:
        glove: an open glove.
        hand: an open hand whose spec has the map's 20 actuators.
        calibration: raw counts -> rad; must cover every glove sensor.
        hand_map: rad -> actuator targets.
        duration: seconds to run; None: until ``stop``.
        stop: an event that ends the run (a signal handler sets it).
        record: an MCAP file for the glove, target and state streams; None: no recording.
        urls: ``(glove URL, hand URL)`` for the recording's metadata.
        status: a text stream for the ``\r``-updated status line, or None.
        status_interval: seconds between status updates.
        glove_timeout: seconds without a glove record that make a glove fault.
        hold_s: seconds the last safe targets are held before the hand is released.
        on_step: called after each command (and simulation step): a viewer's sync.
        on_command: called with (glove sample, safe targets) after each command.

    Raises:
        ConfigError: the calibration lacks a glove sensor, or the hand lacks a map actuator.
        HandOperationError: a glove fault or a link fault (after the hold and release).
    """
    stop = stop or threading.Event()
    names = tuple(glove.sensor_names)
    raw_bits = int(getattr(glove, "raw_bits", 8))
    calibrate = calibration.compiled(names, raw_bits)
    rows = hand_map.matrix[[hand_map_row(n) for n in names]]
    spec = hand.spec
    try:
        columns = np.array([spec.actuator_index(c) for c in HAND_COLUMNS], dtype=int)
    except ConfigError as exc:
        raise ConfigError(f"hand {spec.name!r} lacks an actuator of the glove-to-hand map: {exc}") from None
    recorder: TeleopRecorder | None = None
    summary = TeleopSummary()
    sim = hand.clock if isinstance(hand.clock, SimClock) else None
    last_state: HandState | None = None
    limited_now: list[str] = []
    try:
        if record is not None:
            recorder = TeleopRecorder(record)
            glove_ch = recorder.add_glove(names, raw_bits=raw_bits, url=urls[0])
            targets_ch, state_ch = recorder.add_hand(list(spec.actuator_names), list(spec.joint_names), urls[1])
        start = time.monotonic()
        sim_origin = sim.now() if sim is not None else 0.0
        recent: deque[float] = deque()
        next_status = next_read = start
        while not stop.is_set():
            now = time.monotonic()
            if duration is not None and now - start >= duration:
                summary.stop_reason = "duration"
                break
            try:
                sample = glove.read(timeout=glove_timeout)
            except ProtocolError:
                summary.glove_errors += 1
                continue
            except DeviceTimeout as exc:
                summary.stop_reason, summary.fault = "glove fault", f"glove silent: {exc}"
                break
            except HandOperationError as exc:
                summary.stop_reason, summary.fault = "glove fault", str(exc)
                break
            summary.records += 1
            if recorder is not None:
                recorder.write_glove(glove_ch, sample)
            mapped = calibrate(sample.raw) @ rows
            if not np.all(np.isfinite(mapped)):
                summary.rejected += 1  # never guessed at: the hand keeps its last safe targets
                continue
            base = hand.safety.last_targets
            wanted = np.array(base, dtype=float) if base is not None else spec.actuator_positions(hand.read().positions)
            wanted[columns] = mapped
            try:
                sent = hand.command(wanted)
                if sim is not None:
                    sim.sleep_until(sim_origin + time.monotonic() - start)
                # Read the state each record when it is recorded, else a few times a second
                # for the link's health (a lost link shows as a read timeout).
                state = None
                if recorder is not None or time.monotonic() >= next_read:
                    state = hand.read(timeout=glove_timeout)
                    next_read = time.monotonic() + 0.05
            except (HandOperationError, DeviceTimeout) as exc:
                summary.stop_reason, summary.fault = "link fault", f"hand link: {exc}"
                break
            done = time.time()
            last_state = state or last_state
            summary.commanded += 1
            summary.last_sent = sent
            summary.latency_ms.append((done - sample.time) * 1e3)
            changed = np.abs(sent - wanted) > 1e-6
            summary.limited += int(changed.sum())
            limited_now = [spec.actuator_names[i] for i in np.flatnonzero(changed)]
            if recorder is not None:
                recorder.write(
                    targets_ch,
                    done,
                    {
                        "host_time": done,
                        "glove_seq": int(getattr(sample, "seq", summary.records - 1)),
                        "glove_time": float(sample.time),
                        "wanted": [float(v) for v in wanted],
                        "sent": [float(v) for v in sent],
                    },
                )
                assert state is not None
                recorder.write_state(state_ch, done, state)
            if on_command is not None:
                on_command(sample, sent)
            if on_step is not None:
                on_step()
            now = time.monotonic()
            recent.append(now)
            while recent and now - recent[0] > 1.0:
                recent.popleft()
            if status is not None and now >= next_status:
                stats = getattr(glove, "stats", None)
                summary.glove_lost = int(stats.lost) if stats is not None else 0
                rate = len(recent) / min(1.0, max(now - start, 1e-3))
                status.write("\r" + status_line(summary, rate, limited_now, _link_text(hand, last_state)))
                status.flush()
                next_status = now + status_interval
        else:
            summary.stop_reason = "interrupted"
        summary.elapsed = time.monotonic() - start
        stats = getattr(glove, "stats", None)
        summary.glove_lost = int(stats.lost) if stats is not None else 0
        if status is not None:
            status.write("\r" + status_line(summary, summary.rate, limited_now, _link_text(hand, last_state)) + "\n")
            status.flush()
        if summary.stop_reason != "link fault":
            _hold(hand, hold_s, sim, on_step)
    finally:
        if recorder is not None:
            recorder.close()
        hand.close()  # the release
    if summary.fault:
        held = "held by its own watchdog" if summary.stop_reason == "link fault" else f"held for {hold_s:g} s"
        raise HandOperationError(
            f"teleop stopped on a {summary.stop_reason} after {summary.records} records: "
            f"{summary.fault.rstrip('.')}; the hand was {held}, then released"
        )
    return summary


def _hold(hand: HandInterface, hold_s: float, sim: SimClock | None, on_step: Callable[[], None] | None) -> None:
    """Send the last safe targets again for ``hold_s`` seconds (the watchdog stays active)."""
    last = hand.safety.last_targets
    if last is None or hold_s <= 0:
        return
    target = last.copy()
    end = time.monotonic() + hold_s
    sim_origin = sim.now() if sim is not None else 0.0
    began = time.monotonic()
    while time.monotonic() < end:
        try:
            hand.command(target)
        except HandIOError:
            return  # the link went too: the hand's own watchdog holds from here
        if sim is not None:
            sim.sleep_until(sim_origin + time.monotonic() - began)
        if on_step is not None:
            on_step()
        time.sleep(0.02)


def open_and_run(
    glove_url: str,
    hand_url: str,
    *,
    cal: str | None = None,
    map_name: str | None = None,
    view: bool = False,
    **options: Any,
) -> TeleopSummary:
    """Open the calibration, the map, the glove and the hand by name/URL, then :func:`run_teleop`.

    Args:
        glove_url: glove URL.
        hand_url: hand URL.
        cal: calibration name or file (default ``nominal``).
        map_name: map rules name/file or Shadow matrix ``.txt`` (default the thesis's rules).
        view: show the hand in MuJoCo's viewer (:func:`handio.teleop.view.teleop_viewer`).
        **options: passed to :func:`run_teleop`.

    Raises:
        ConfigError: a bad calibration, map or URL.
        HandInitializationError: the glove or the hand did not open; no display for ``view``.
        HandOperationError: as :func:`run_teleop`.
    """
    from backends.cyberglove.calibration import load_calibration
    from backends.cyberglove.handmap import DEFAULT_MAP, load_hand_map
    from handio.registry import open_glove, open_hand

    calibration = load_calibration(cal or "nominal")
    hand_map = load_hand_map(map_name or DEFAULT_MAP)
    if options.get("record") is not None:
        from handio.files import check_output

        check_output(options["record"], "--record", inputs=[p for p in (cal, map_name) if p])
    if view:
        from handio.teleop.view import _require_display

        _require_display()  # before anything opens
    # The hand first: a glove streams from its open on, and records queued while a hand
    # opens would reach it late.
    hand = open_hand(hand_url)
    viewer = None
    glove = None
    try:
        hand.wait_ready()
        if view:
            from handio.teleop.view import teleop_viewer

            viewer = teleop_viewer(hand)
            options["on_step"] = viewer.step
        glove = open_glove(glove_url)
    except BaseException:
        if viewer is not None:
            viewer.close()
        hand.close()
        raise
    try:
        return run_teleop(glove, hand, calibration, hand_map, urls=(glove_url, hand_url), **options)
    finally:
        if viewer is not None:
            viewer.close()
        glove.close()
