"""A portfolio of babbling learners that share one trial budget (beyond the thesis).

The thesis's framework takes any optimiser through the same three hooks (§6.3.2, 1*-3*), and no
single method wins every task of ``benchmarks/LEARNING.md``: the local PSO with a learned start
passes the thinner cylinder where CMA-ES does not, CMA-ES passes the star prism's stages where
every swarm stalls. A portfolio runs several methods on the same :class:`SearchProblem`, each
with its own generator drawn from the run's, and gives each the next batch in turn so that
their trials stay in the proportions of ``shares``. The portfolio's best is the best of all its
members' trials; each member searches on its own (no member's restart or swarm is moved by
another's best, so each runs as it would alone, on its share of the budget).

The state as plain data is each member's :meth:`~gist.learn.base.Optimizer.state_dict`, so a
resumed portfolio asks what the uninterrupted one would.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from gist.learn.base import OPTIMIZERS, Optimizer, SearchProblem
from gist.learn.evaluation import Score


class Portfolio(Optimizer):
    """Several optimisers, one budget, batches in turn by trial shares.

    Args:
        problem: bounds and active dimensions (every member's).
        rng: the run's random generator; each member gets its own generator seeded from it.
        members: per member, ``{"optimizer": registered name, "settings": {...}}``.
        shares: per member, its share of the trials (default equal); a member asks next when
            its trials over its share are the least of the members still searching.
        tie_break: rank the portfolio's best by closeness too (as the members' ``tie_break``).

    Raises:
        ValueError: no member, an unknown optimiser, or shares that are not positive.
    """

    name = "portfolio"

    def __init__(
        self,
        problem: SearchProblem,
        rng: np.random.Generator,
        *,
        members: Sequence[Mapping[str, Any]],
        shares: Sequence[float] | None = None,
        tie_break: bool = True,
    ) -> None:
        super().__init__(problem, rng)
        plain: list[dict[str, Any]] = [
            {"optimizer": str(m["optimizer"]), "settings": dict(m.get("settings", {}))} for m in members
        ]
        self.settings = {"members": plain, "shares": None if shares is None else list(shares), "tie_break": tie_break}
        if not plain:
            raise ValueError("Portfolio.members: [] must hold at least one optimiser")
        weights = np.ones(len(plain)) if shares is None else np.asarray(shares, dtype=float)
        if weights.shape != (len(plain),) or not np.all(weights > 0):
            raise ValueError(f"Portfolio.shares: {shares!r} must be one positive number per member")
        self._shares = weights / weights.sum()
        self.tie_break = tie_break
        self.members: list[Optimizer] = []
        for i, m in enumerate(plain):
            if m["optimizer"] not in OPTIMIZERS or m["optimizer"] == self.name:
                raise ValueError(f"Portfolio.members[{i}].optimizer: unknown {m['optimizer']!r}")
            child = np.random.default_rng(int(rng.integers(2**63)))
            self.members.append(OPTIMIZERS[m["optimizer"]](problem, child, **m["settings"]))
        self.best_x = self.members[0].best_x.copy()
        self._turn: int | None = None

    def _next(self) -> int:
        searching = [i for i, m in enumerate(self.members) if not m.done]
        return min(searching, key=lambda i: (self.members[i].trials / self._shares[i], i))

    def _exhausted(self) -> bool:
        return all(m.done for m in self.members)

    def _ask(self) -> np.ndarray:
        self._turn = self._next()
        return self.members[self._turn].ask()

    def _tell(self, xs: np.ndarray, scores: list[Score]) -> None:
        assert self._turn is not None
        self.members[self._turn].tell(xs, scores)
        self._turn = None
        self.iteration = sum(m.iteration for m in self.members)

    def cancel(self) -> None:
        """Forget the last batch: its member's too."""
        if self._turn is not None:
            self.members[self._turn].cancel()
            self._turn = None
        super().cancel()

    def describe(self) -> dict[str, Any]:
        """Settings for logs, with each member's description and trials."""
        return {
            **super().describe(),
            "members": [{**m.describe(), "trials": m.trials} for m in self.members],
            "shares": self._shares.tolist(),
        }

    def _state(self) -> dict[str, Any]:
        return {"members": [m.state_dict() for m in self.members]}

    def _load_state(self, data: Mapping[str, Any]) -> None:
        states = data["members"]
        if not isinstance(states, list) or len(states) != len(self.members):
            raise ValueError(f"members: not {len(self.members)} member states")
        for i, (m, s) in enumerate(zip(self.members, states)):
            try:
                m.load_state(s)
            except ValueError as exc:
                raise ValueError(f"members[{i}]: {exc}") from None
        self._turn = None


OPTIMIZERS["portfolio"] = Portfolio
