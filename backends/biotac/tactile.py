"""BioTac contact levels and the :class:`~handio.interface.TactileInterface` over any source.

Contact is judged against a baseline tared at no contact (SynTouch's advice, BioTac SP Product Manual): the
mean of the first ``tare_samples`` fresh readings, or of those after :meth:`BiotacContact.tare`.
A source that repeats slow values between refreshes (the Shadow palm's rotation sends PDC once
every 11 cycles) marks which readings carry a new PDC, so that a tare averages distinct samples
rather than one sample counted eleven times.
The level is the PDC rise above the baseline on a count scale (``DEFAULT_PDC_THRESHOLDS``, the
project's choice within the 10-30 count contact threshold the sources suggest); electrodes lift
a reading to at least level 1 when more than ``electrode_count`` of them dropped by more than
``electrode_drop`` counts (the BTSPLIB contact detector's rule), which catches light touches that
PDC alone misses.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Protocol

import numpy as np

from backends.biotac.spi import BiotacValues, SpiTransport, decode_frame, read_frame
from gist.fingers import FINGERS, FingerName
from handio.errors import ConfigError
from handio.interface import TactileInterface
from handio.tactile import contact_level
from handio.types import TactileReading

DEFAULT_PDC_THRESHOLDS: tuple[float, ...] = (15.0, 50.0, 150.0, 400.0, 800.0)
"""PDC counts above baseline at which levels 1..5 begin."""


class BiotacContact:
    """Baseline taring and contact level of one BioTac.

    Args:
        tare_samples: fresh readings (a new PDC sample each) averaged into the baseline.
        thresholds: PDC counts above baseline where levels 1..5 begin (ascending).
        electrode_drop: counts an electrode must fall below its baseline to count as pressed.
        electrode_count: more pressed electrodes than this mean contact.

    Raises:
        ConfigError: a non-positive ``tare_samples`` or thresholds not ascending.
    """

    def __init__(
        self,
        tare_samples: int = 50,
        thresholds: Sequence[float] = DEFAULT_PDC_THRESHOLDS,
        *,
        electrode_drop: float = 50.0,
        electrode_count: int = 4,
    ) -> None:
        if tare_samples < 1:
            raise ConfigError(f"tare_samples must be >= 1, got {tare_samples!r}")
        if list(thresholds) != sorted(thresholds):
            raise ConfigError(f"thresholds must ascend, got {list(thresholds)!r}")
        self.tare_samples = tare_samples
        self.thresholds = tuple(float(t) for t in thresholds)
        self.electrode_drop = electrode_drop
        self.electrode_count = electrode_count
        self.tare()

    def tare(self) -> None:
        """Forget the baseline; the next ``tare_samples`` readings form a new one."""
        self._pdc_sum = 0.0
        self._elec_sum: np.ndarray | None = None
        self._n = 0
        self.baseline_pdc: float | None = None
        self.baseline_electrodes: np.ndarray | None = None

    @property
    def tared(self) -> bool:
        """True once a baseline exists."""
        return self.baseline_pdc is not None

    @property
    def tare_count(self) -> int:
        """Fresh readings averaged so far into the baseline being tared (``tare_samples`` once
        tared).
        """
        return self._n

    def update(self, values: BiotacValues, *, fresh: bool = True) -> TactileReading:
        """Judge one reading; while taring it reads level 0 and, if fresh, joins the baseline.

        Args:
            values: the newest value of every channel.
            fresh: the reading carries a new PDC sample (False: PDC repeats an earlier one).

        Returns:
            The reading: level 0..5 and ``pressure`` = PDC above baseline (raw counts).
        """
        raw = values.as_raw()
        if self.baseline_pdc is None:
            if not fresh:
                return TactileReading(level=0, pressure=0.0, raw=raw)
            self._pdc_sum += values.pdc
            elec = values.electrodes.astype(float)
            self._elec_sum = elec if self._elec_sum is None else self._elec_sum + elec
            self._n += 1
            if self._n >= self.tare_samples:
                self.baseline_pdc = self._pdc_sum / self._n
                self.baseline_electrodes = self._elec_sum / self._n
            return TactileReading(level=0, pressure=0.0, raw=raw)
        assert self.baseline_electrodes is not None
        rise = float(values.pdc) - self.baseline_pdc
        level = contact_level(rise, self.thresholds)
        drops = self.baseline_electrodes - values.electrodes
        if level == 0 and int(np.sum(drops > self.electrode_drop)) > self.electrode_count:
            level = 1
        return TactileReading(level=level, pressure=max(rise, 0.0), raw=raw)


class BiotacSource(Protocol):
    """Anything that yields the newest BioTac values per finger (:data:`gist.fingers.FINGERS`)."""

    def read_biotac(self, timeout: float | None) -> Mapping[str, BiotacValues]:
        """Newest values per fingertip; raises DeviceTimeout when none came in ``timeout`` s."""
        ...


class BiotacTactile(TactileInterface):
    """Fingertip BioTacs as a :class:`~handio.interface.TactileInterface`.

    Fed by a :class:`BiotacSource`: the Shadow hand's CAN tactile frames
    (:class:`backends.shadow_can.ShadowCanHand` is one) or a standalone SPI adapter
    (:class:`SpiBiotacSource`).

    Args:
        source: where the values come from.
        tare_samples: readings per tip averaged into its baseline.
        thresholds: PDC counts above baseline where levels 1..5 begin.
    """

    def __init__(
        self,
        source: BiotacSource,
        *,
        tare_samples: int = 50,
        thresholds: Sequence[float] = DEFAULT_PDC_THRESHOLDS,
    ) -> None:
        self.source = source
        self._tare_samples = tare_samples
        self._thresholds = tuple(thresholds)
        self._contact: dict[str, BiotacContact] = {}
        self._mark_open()

    def tare(self) -> None:
        """Re-tare every tip at the next readings (call it with nothing touching)."""
        for contact in self._contact.values():
            contact.tare()

    def _read_tactile(self, timeout: float | None) -> dict[str, TactileReading]:
        readings = {}
        for finger, values in self.source.read_biotac(timeout).items():
            contact = self._contact.get(finger)
            if contact is None:
                contact = self._contact[finger] = BiotacContact(self._tare_samples, self._thresholds)
            readings[finger] = contact.update(values)
        return readings


class SpiBiotacSource:
    """BioTacs read directly over a standalone SPI adapter, one sampling frame per read.

    Args:
        transport: the adapter (see :class:`~backends.biotac.spi.SpiTransport`).
        fingers: the fingertip name of each BioTac on the adapter's select lines, in order.
        electrodes: 19 (BioTac) or 24 (BioTac SP).

    Raises:
        ConfigError: ``fingers`` does not name one tip per sensor on the transport.
    """

    def __init__(self, transport: SpiTransport, fingers: Sequence[FingerName], electrodes: int = 19) -> None:
        if len(fingers) != transport.n_sensors:
            raise ConfigError(f"fingers: {len(fingers)} names {list(fingers)!r} for {transport.n_sensors} BioTacs")
        unknown = [f for f in fingers if f not in FINGERS]
        if unknown:
            # Readings are keyed by finger all the way to a state gist's contact.<finger>.
            raise ConfigError(f"fingers: {unknown!r} not finger names; use some of {list(FINGERS)}")
        self.transport = transport
        self.fingers = tuple(fingers)
        self.electrodes = electrodes
        self._last: dict[str, BiotacValues] = {}

    def read_biotac(self, timeout: float | None) -> dict[str, BiotacValues]:
        """Sample one frame from every BioTac (``timeout`` is the transport's business)."""
        frames = read_frame(self.transport, self.electrodes)
        for finger, words in zip(self.fingers, frames):
            self._last[finger] = decode_frame(words, self.electrodes, self._last.get(finger))
        return dict(self._last)
