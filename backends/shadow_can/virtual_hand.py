"""The virtual hand's runner: a :class:`~backends.shadow_can.firmware.HandFirmware` answering on a
python-can bus, in a thread, on the wall clock (``handio virtual-hand`` and the tests' in-process
hands).
"""

from __future__ import annotations

import heapq
import threading
import time
from collections.abc import Callable

import can
import numpy as np

from backends.shadow_can.firmware import HandFirmware
from handio.errors import ConfigError


class VirtualHand:
    """Runs a :class:`HandFirmware` on a python-can bus, in a thread, on the wall clock.

    Args:
        bus: the bus to answer on (the virtual hand owns it and shuts it down on stop).
        firmware: the emulated palm.
        clock: the hand's clock, s (default ``time.perf_counter``).
    """

    def __init__(
        self,
        bus: can.BusABC,
        firmware: HandFirmware,
        clock: Callable[[], float] = time.perf_counter,
    ) -> None:
        self.bus = bus
        self.firmware = firmware
        self.clock = clock
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._delayed: list[tuple[float, int, can.Message]] = []
        self._order = 0
        self.send_errors = 0
        self.exception: BaseException | None = None

    def start(self) -> VirtualHand:
        """Start answering in a daemon thread; returns self."""
        if self._thread is not None:
            raise ConfigError("VirtualHand.start(): already running")
        self._thread = threading.Thread(target=self._run_guarded, name="VirtualHand", daemon=True)
        self._thread.start()
        return self

    def stop(self, timeout: float = 2.0) -> None:
        """Stop the thread and shut the bus down. Safe to repeat."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout)
        self.bus.shutdown()

    def run(self) -> None:
        """Answer until :meth:`stop` (or KeyboardInterrupt) in the calling thread.

        Frames that queued up while the emulator was busy are taken together, and of several
        command images only the newest is answered (the older ones count as
        ``FirmwareStats.overruns``): a real palm that misses its deadline skips the cycle, it
        never answers a backlog of stale ones, which would put every later answer out of date.
        """
        fw = self.firmware
        close_id = fw.codec.command_close_id
        while not self._stop.is_set():
            now = self.clock()
            wait = min(fw.next_deadline(), self._delayed[0][0] if self._delayed else np.inf) - now
            msg = self.bus.recv(timeout=min(max(wait, 0.0), 0.05))
            batch = [] if msg is None else [msg]
            while msg is not None and len(batch) < 1000:
                msg = self.bus.recv(0)
                if msg is not None:
                    batch.append(msg)
            closes = [i for i, m in enumerate(batch) if m.arbitration_id == close_id]
            stale = set(closes[:-1])
            fw.stats.overruns += len(stale)
            now = self.clock()
            out = fw.tick(now)
            for i, frame in enumerate(batch):
                if i not in stale:
                    out += fw.on_frame(frame, now)
            self._send(out, now)

    def _run_guarded(self) -> None:
        try:
            self.run()
        except BaseException as exc:  # noqa: BLE001 - kept for the owner to inspect
            self.exception = exc

    def _send(self, frames: list[can.Message], now: float) -> None:
        delay = self.firmware.faults.delay
        for frame in frames:
            self._order += 1
            heapq.heappush(self._delayed, (now + delay, self._order, frame))
        while self._delayed and self._delayed[0][0] <= now:
            _, _, frame = heapq.heappop(self._delayed)
            try:
                self.bus.send(frame)
            except can.CanError:
                self.send_errors += 1
