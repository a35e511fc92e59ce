"""Link health: what a hand behind a link (a CAN bus, a socketcand server) went through.

:class:`LinkHealth` is backend-neutral: a driver with a link fills it in
(:meth:`handio.interface.HandInterface.link_health`; None for hands without one, such as MuJoCo
or the fake hand), :func:`handio.controller.stream_trial` returns it as ``TrialRecord.health``,
and ``handio play`` prints :meth:`LinkHealth.table` and exits 3 on :meth:`LinkHealth.faults`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from handio.errors import ConfigError


@dataclass(frozen=True)
class LinkHealth:
    """A link's health over a window (since the hand opened, or since ``link_health(reset=True)``).

    Attributes:
        cycles_sent: command cycles the host sent.
        late: cycles whose complete answer came, but after ``answer_timeout``.
        lost: cycles whose complete answer never came (missing echo or a missing frame).
        longest_gap_s: longest time without a complete, timely answer, s (up to now when the
            link is down).
        watchdog_halts: motors the hand's own watchdog stopped while the host was commanding
            them (each motor halt counts once); halts after the host stopped on purpose do not.
        motor_flags: actuator name -> fault flag names the hand reported for it in the window
            (``hbridge_fault``, ``over_temperature``, ...; the watchdog's ``no_demand`` is in
            ``watchdog_halts`` instead).
        link_losses: times nothing timely came back for ``answer_timeout`` (the host then
            stops demanding motion).
        max_late_s: the latest answer's delay after its command, s (0: none late).
        answer_timeout_s: the driver's answer timeout, s.
        period_s: the host's cycle period, s (0: not a cyclic link).
        skipped: schedule slots that passed without a cycle (the host's cycle thread woke up
            after a later slot had begun; the achieved rate is below the nominal one by these).
        held: cycle ticks the host held back because its pipeline of unanswered images was
            full (a hand that far behind would skip them).
        late_starts: cycles that started more than half a period after their slot.
        after_next_sync: cycles answered complete and in time, but after the next cycle's
            command had gone out (a pipelined host uses them; "answered before the next sync"
            counts them lost).
        jitter_s: cycle start minus slot time, s, as (p50, p99, max) over the window (the
            schedule's jitter, not the time between starts); None without cycles.
        round_trip_s: command out to complete answer in, s, as (p50, p99, max); None without
            answers.
        cause: why the link is down now ("hand silent for 0.050 s", "server gone: connection
            reset by peer", "bus-off", ...); None while it is up.
    """

    cycles_sent: int = 0
    late: int = 0
    lost: int = 0
    longest_gap_s: float = 0.0
    watchdog_halts: int = 0
    motor_flags: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    link_losses: int = 0
    max_late_s: float = 0.0
    answer_timeout_s: float = 0.0
    period_s: float = 0.0
    skipped: int = 0
    held: int = 0
    late_starts: int = 0
    after_next_sync: int = 0
    jitter_s: tuple[float, float, float] | None = None
    round_trip_s: tuple[float, float, float] | None = None
    cause: str | None = None

    @property
    def untimely(self) -> int:
        """Cycles without a timely answer: lost plus late."""
        return self.lost + self.late

    def faults(
        self, max_lost: LossLimit | None = None, *, allow_halts: bool = False, allow_flags: bool = False
    ) -> list[str]:
        """What makes this link unfit for a trial, one short phrase each (empty: fit).

        Args:
            max_lost: most cycles without a timely answer (lost + late); default 0.1 %.
            allow_halts: do not count watchdog halts as a fault.
            allow_flags: do not count motor fault flags as a fault.
        """
        limit = max_lost or LossLimit.parse("0.1%")
        found = []
        if self.cause is not None:
            found.append(f"link down: {self.cause}")
        if self.link_losses:
            found.append(f"link lost {self.link_losses} time(s)")
        if self.untimely > limit.count(self.cycles_sent):
            found.append(f"{self.untimely} of {self.cycles_sent} cycles lost or late (limit {limit})")
        if self.watchdog_halts and not allow_halts:
            found.append(f"{self.watchdog_halts} watchdog halt(s)")
        if self.motor_flags and not allow_flags:
            found.append("motor flags " + ", ".join(f"{a}: {' '.join(f)}" for a, f in sorted(self.motor_flags.items())))
        return found

    def _not_sent(self) -> str:
        parts = [f"{self.skipped} slots skipped"] * bool(self.skipped) + [f"{self.held} held"] * bool(self.held)
        return f" ({', '.join(parts)})" if parts else ""

    def table(self) -> str:
        """A short, aligned table for a terminal."""
        pct = 100.0 * self.lost / self.cycles_sent if self.cycles_sent else 0.0
        late = f"{self.late}" + (f" (latest {self.max_late_s * 1e3:.1f} ms after its command)" if self.late else "")
        flags = ", ".join(f"{a}: {' '.join(f)}" for a, f in sorted(self.motor_flags.items())) or "none"
        rows = [
            ("cycles sent", f"{self.cycles_sent}" + self._not_sent()),
            ("lost", f"{self.lost} ({pct:.2f} %)"),
            ("late", late),
            ("longest gap", f"{self.longest_gap_s * 1e3:.1f} ms (answer timeout {self.answer_timeout_s * 1e3:.0f} ms)"),
            ("link lost", f"{self.link_losses} time(s)"),
            ("watchdog halts", f"{self.watchdog_halts}"),
            ("motor flags", flags),
        ]
        if self.jitter_s is not None:
            p50, p99, top = (v * 1e3 for v in self.jitter_s)
            rows.append(("cycle jitter", f"p50 {p50:.2f} / p99 {p99:.2f} / max {top:.2f} ms ({self.late_starts} late)"))
        if self.round_trip_s is not None:
            p50, p99, top = (v * 1e3 for v in self.round_trip_s)
            rows.append(("round trip", f"p50 {p50:.2f} / p99 {p99:.2f} / max {top:.2f} ms"))
        if self.cause is not None:
            rows.append(("link down", self.cause))
        width = max(len(k) for k, _ in rows)
        return "link health:\n" + "\n".join(f"  {k:<{width}}  {v}" for k, v in rows)


def percentile(values: Sequence[float]) -> tuple[float, float, float] | None:
    """(p50, p99, max) of ``values`` (nearest rank, no interpolation), or None when empty."""
    if not values:
        return None
    ordered = sorted(values)
    n = len(ordered)

    def rank(q: float) -> float:
        return ordered[min(n - 1, max(0, math.ceil(q * n) - 1))]

    return rank(0.50), rank(0.99), ordered[-1]


@dataclass(frozen=True)
class LossLimit:
    """A limit on lost cycles: a count (``5``) or a share of the cycles sent (``0.1%``)."""

    value: float
    percent: bool

    @classmethod
    def parse(cls, text: str) -> LossLimit:
        """``"0.1%"`` or ``"5"``.

        Raises:
            ConfigError: neither a non-negative count nor a percentage in [0, 100].
        """
        raw = text.strip()
        try:
            if raw.endswith("%"):
                value = float(raw[:-1])
                if not 0.0 <= value <= 100.0:
                    raise ValueError
                return cls(value, True)
            count = int(raw)
            if count < 0:
                raise ValueError
            return cls(float(count), False)
        except ValueError:
            raise ConfigError(f"{text!r}: give a count of cycles (5) or a percentage (0.1%)") from None

    def count(self, cycles_sent: int) -> float:
        """The most cycles allowed out of ``cycles_sent``."""
        return self.value / 100.0 * cycles_sent if self.percent else self.value

    def __str__(self) -> str:
        return f"{self.value:g} %" if self.percent else f"{int(self.value)} cycles"
