"""Learning one gait cycle and repeating it (beyond the thesis; §6.4's star-prism gait).

A gait repeats its cycle: in the star prism's demonstration each cycle turns the prism by one
indent with the same meta motions of the same fingers (thumb 7-6-4, first finger 5-8-3-1, ...).
The gist's parameters (Eq. 6.2) give every cycle its own motions, so a search of two cycles has
about twice the dimensions of one, and the second cycle's stages are met only once the first
cycle's are. :class:`Cycled` searches the first cycle's parameters and copies them onto the
later cycles' matching motions (:func:`cycle_ties`): the later cycles start as the first one
repeated, and every change of the first cycle moves them too. A start time is copied with the
demonstration's shift between the two motions, so the copy starts as far into its cycle as the
original into its own. A later cycle's motion without a match in the first (a twitch the
extraction found in one cycle only) is searched on its own, as without ties.

The copy repeats joint *changes*: a cycle repeated this way repeats the motion only where the
cycle brings the hand back to the grasp it started from, which is what a gait does.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from gist.learn.base import OPTIMIZERS, Optimizer, SearchProblem
from gist.learn.evaluation import Score

_NAME = re.compile(r"^(\d+):([A-Z]{2})(\d+)\.(.+)$")
"""A parameter's name in :class:`gist.params.ParameterSpace`: ``<motion>:<finger><label>.<joint or start>``."""


def cycle_ties(
    names: Sequence[str],
    stage: np.ndarray,
    searchable: np.ndarray,
    x0: np.ndarray,
    cycles: Sequence[Sequence[int]],
) -> list[list[float]]:
    """The later cycles' parameters that copy the first cycle's: ``[dst, src, offset]`` rows.

    A motion of a later cycle matches the first cycle's motion of the same finger and meta
    motion label of the same rank (the second thumb 7 of cycle 2 matches the second of cycle 1);
    each of its searchable parameters copies the same parameter of that motion, a start time
    with ``offset = x0[dst] - x0[src]`` (the demonstration's shift), a joint change with 0.

    Args:
        names: per dimension, its name (``2:TH7.start``, ``2:TH7.THJ3``).
        stage: per dimension, its stage (0-based).
        searchable: per dimension, whether it is searched.
        x0: the demonstration's values.
        cycles: per cycle, its stages (0-based), the first cycle first.

    Raises:
        ValueError: a name not of that form.
    """
    cycle_of = {k: c for c, ks in enumerate(cycles) for k in ks}
    motions: dict[int, dict[tuple[str, str], list[int]]] = {}  # cycle -> (finger, label) -> motions in order
    params: dict[int, dict[str, int]] = {}  # motion -> param -> dimension
    for d, name in enumerate(names):
        m = _NAME.match(name)
        if m is None:
            raise ValueError(f"names[{d}]: {name!r} is not '<motion>:<finger><label>.<parameter>'")
        motion, finger, label, param = int(m.group(1)), m.group(2), m.group(3), m.group(4)
        if motion not in params:
            c = cycle_of.get(int(stage[d]))
            if c is not None:
                motions.setdefault(c, {}).setdefault((finger, label), []).append(motion)
        params.setdefault(motion, {})[param] = d
    ties: list[list[float]] = []
    first = motions.get(0, {})
    for c in range(1, len(cycles)):
        for key, later in motions.get(c, {}).items():
            for src_motion, dst_motion in zip(first.get(key, []), later):
                for param, dst in params[dst_motion].items():
                    src = params[src_motion].get(param)
                    if src is None or not (searchable[dst] and searchable[src]):
                        continue
                    offset = float(x0[dst] - x0[src]) if param == "start" else 0.0
                    ties.append([dst, src, offset])
    return sorted(ties)


class Cycled(Optimizer):
    """An optimiser that searches the first cycle and repeats it (module docstring).

    Args:
        problem: the whole parameter vector's problem.
        rng: the run's random generator (the inner optimiser's).
        inner: the registered optimiser that searches (``cma-restarts``).
        inner_settings: its settings.
        ties: ``[dst, src, offset]`` rows (:func:`cycle_ties`): ``x[dst] = x[src] + offset``,
            clipped into ``dst``'s bounds.

    Raises:
        ValueError: a tie that names no dimension, copies a copy, or an unknown ``inner``.
    """

    name = "cycled"

    def __init__(
        self,
        problem: SearchProblem,
        rng: np.random.Generator,
        *,
        inner: str,
        inner_settings: Mapping[str, Any] | None = None,
        ties: Sequence[Sequence[float]] = (),
    ) -> None:
        super().__init__(problem, rng)
        rows = [[int(t[0]), int(t[1]), float(t[2])] for t in ties]
        self.settings = {"inner": inner, "inner_settings": dict(inner_settings or {}), "ties": rows}
        dst = np.array([r[0] for r in rows], dtype=int)
        src = np.array([r[1] for r in rows], dtype=int)
        if rows and (min(dst.min(), src.min()) < 0 or max(dst.max(), src.max()) >= problem.dim):
            raise ValueError(f"Cycled.ties: a dimension outside 0..{problem.dim - 1}")
        if len(set(dst.tolist())) != len(dst) or set(dst.tolist()) & set(src.tolist()):
            raise ValueError("Cycled.ties: a dimension copied twice, or a copy copied")
        if inner not in OPTIMIZERS or inner == self.name:
            raise ValueError(f"Cycled.inner: unknown {inner!r}")
        self._dst, self._src = dst, src
        self._offset = np.array([r[2] for r in rows], dtype=float)
        searchable = problem.searchable.copy()
        searchable[dst] = False  # the inner search never moves a copy
        self.inner_problem = replace(problem, searchable=searchable, x0=self.expand(problem.x0[None, :])[0])
        self.inner = OPTIMIZERS[inner](self.inner_problem, rng, **self.settings["inner_settings"])
        self.tie_break = self.inner.tie_break
        self.best_x = self.expand(self.inner.best_x[None, :])[0]
        self._asked: np.ndarray | None = None

    def expand(self, xs: np.ndarray) -> np.ndarray:
        """Rows with every copy set from its original (``x[dst] = x[src] + offset``, clipped)."""
        out = np.array(xs, dtype=float)
        p = self.problem
        out[:, self._dst] = np.clip(out[:, self._src] + self._offset, p.lower[self._dst], p.upper[self._dst])
        return out

    def _exhausted(self) -> bool:
        return self.inner.done

    def _ask(self) -> np.ndarray:
        self._asked = self.inner.ask()
        return self.expand(self._asked)

    def _tell(self, xs: np.ndarray, scores: list[Score]) -> None:
        assert self._asked is not None
        self.inner.tell(self._asked, scores)
        self._asked = None
        self.iteration = self.inner.iteration

    def cancel(self) -> None:
        """Forget the last batch, the inner optimiser's too."""
        if self._asked is not None:
            self.inner.cancel()
            self._asked = None
        super().cancel()

    def describe(self) -> dict[str, Any]:
        """Settings for logs: the inner optimiser's and the number of copies."""
        return {**super().describe(), "inner": self.inner.describe(), "tied": len(self._dst)}

    def _state(self) -> dict[str, Any]:
        return {"inner": self.inner.state_dict()}

    def _load_state(self, data: Mapping[str, Any]) -> None:
        try:
            self.inner.load_state(data["inner"])
        except ValueError as exc:
            raise ValueError(f"inner: {exc}") from None
        self._asked = None


OPTIMIZERS["cycled"] = Cycled
