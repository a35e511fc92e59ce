"""Fingertip contact levels, the thesis's BioTac scale (Fig. 6.20): 0 none .. 5 dangerous."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

DEFAULT_LEVEL_THRESHOLDS_N: tuple[float, ...] = (0.05, 0.5, 2.0, 5.0, 10.0)
"""Force (N) at which levels 1..5 begin. Level 5 is above 10 N, which the thesis calls an
invalid contact (Chapter 6: simulated contacts above 10 N)."""


def contact_level(force: float, thresholds: Sequence[float] = DEFAULT_LEVEL_THRESHOLDS_N) -> int:
    """Map a contact force (or tared pressure) to a level 0..len(thresholds).

    Args:
        force: normal contact force, N (or pressure in the thresholds' unit).
        thresholds: ascending values at which each level begins.
    """
    return int(np.searchsorted(np.asarray(thresholds), force, side="right"))
