"""Learning with simple human reward (thesis Chapter 7, Eq. 7.1-7.6).

A solution learned in simulation rarely works as it is on the real hand. The person who
demonstrated sits beside the robot; after each trial they say whether it was *better*,
*worse* or *equal* compared with the previous trial, or nothing. One parameter changes per
trial, so the answer can be pinned on it:

1. pick a parameter ``i`` whose bound width ``U_i - L_i`` is above ``min_width`` (2 degrees for
   angles), at random, or among those well above the average width (``selection="wide"``);
2. move it, Eq. 7.1-7.2: ``p' = p + f(R_i)`` with ``f`` a uniform random value in
   ``[L_i - p_i, 0]`` if the parameter's last reward ``R_i < 0`` and in ``[0, U_i - p_i]`` if
   ``R_i > 0``;
3. run the trial; its tactile score is ``S_c = sum of BioTac contact levels over fingers and
   samples`` (Sec. 7.2.4);
4. the new score from the answer, Eq. 7.3 (``better``: ``S_c`` if ``S_c > S`` else ``S + delta``;
   ``worse``: ``S_c`` if ``S_c < S`` else ``S - delta``; ``equal``: ``S``; no answer: ``S_c``);
5. the reward, Eq. 7.4: ``R_i = (p'_i - p_i)(S' - S)``;
6. the bounds, Eq. 7.5 after ``better`` (the previous value was the worse one: cut at ``p`` on
   the side away from ``p'``) and Eq. 7.6 after ``worse`` (cut at ``p'`` on the side beyond it).

The loop ends when no parameter is wider than ``min_width``; with the cut at the middle of the
range this takes ``ceil(log2(90))`` = 7 answers per 90-degree parameter, so about ``7 d_m``
answers (Sec. 7.2.5). Without any answer it reduces to babbling on the tactile score.

Interpretations (the thesis leaves these open):

- ``R_i = 0`` (before parameter ``i`` was ever moved, or after ``equal``) makes Eq. 7.2 a zero
  step: the trial would repeat the previous one and teach nothing. Here the direction is then
  drawn at random (a fair coin), and the step is drawn as Eq. 7.2 draws it for that sign.
- The parameter keeps its new value ``p'`` after every trial (the update of Eq. 7.1 is not
  undone after ``worse``); the reward's sign sends the next move of that parameter back, and
  the bound cut keeps it out of the range already judged worse.
- "The best solution" is the one with the highest score ``S'`` seen; it is kept and returned.

Pure: the caller runs the trials and asks the person (see :mod:`handio.learning.refine`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

Answer = Literal["better", "worse", "equal"]
ANSWERS: tuple[Answer, ...] = ("better", "worse", "equal")
Selection = Literal["random", "wide"]


def new_score(previous: float, tactile: float, answer: Answer | None, delta: float) -> float:
    """Eq. 7.3: the overall score of this trial from its tactile score and the answer.

    Args:
        previous: the previous overall score ``S``.
        tactile: this trial's tactile score ``S_c``.
        answer: the person's comparison with the previous trial, or None (no answer).
        delta: the step ``Delta`` applied when the answer contradicts the tactile score.

    Raises:
        ValueError: an answer that is not better/worse/equal/None.
    """
    if answer is None:
        return tactile
    if answer == "better":
        return tactile if tactile > previous else previous + delta
    if answer == "worse":
        return tactile if tactile < previous else previous - delta
    if answer == "equal":
        return previous
    raise ValueError(f"answer must be one of {ANSWERS} or None, got {answer!r}")


def reward(p_old: float, p_new: float, s_old: float, s_new: float) -> float:
    """Eq. 7.4: ``R = (p' - p)(S' - S)``."""
    return (p_new - p_old) * (s_new - s_old)


def cut_bounds(lower: float, upper: float, p_old: float, p_new: float, answer: Answer | None) -> tuple[float, float]:
    """Eq. 7.5 (better) and Eq. 7.6 (worse): the new ``[L, U]`` of the moved parameter.

    ``better``: the previous value was the worse one, so the range beyond it, seen from the
    new value, is dropped. ``worse``: the new value was the worse one, so the range beyond it
    is dropped. Other answers, or no move, keep the bounds.
    """
    if answer == "better":
        if p_new > p_old:
            return p_old, upper
        if p_new < p_old:
            return lower, p_old
    elif answer == "worse":
        if p_new < p_old:
            return p_new, upper
        if p_new > p_old:
            return lower, p_new
    return lower, upper


def step(p: float, lower: float, upper: float, last_reward: float, rng: np.random.Generator) -> float:
    """Eq. 7.1-7.2: the new value of one parameter (see the module note on ``R = 0``)."""
    direction = np.sign(last_reward) if last_reward != 0 else rng.choice((-1.0, 1.0))
    if direction < 0:
        return p + rng.uniform(lower - p, 0.0)
    return p + rng.uniform(0.0, upper - p)


def check_box(learner: Any) -> int:
    """Make a learner's ``params``, ``lower``, ``upper`` and ``min_width`` float arrays, checked (either mode).

    ``min_width`` may be one value for every parameter; the arrays are copies, so the caller's
    lists are never changed by the learner.

    Returns:
        The parameter count ``d``.

    Raises:
        ValueError: a bound of another length than ``params``, or a value outside its bounds.
    """
    p = learner.params = np.array(learner.params, dtype=float)
    d = p.shape[0]
    lo = learner.lower = np.array(learner.lower, dtype=float)
    hi = learner.upper = np.array(learner.upper, dtype=float)
    learner.min_width = np.broadcast_to(np.asarray(learner.min_width, dtype=float), (d,)).copy()
    for name, bound in (("lower", lo), ("upper", hi)):
        if bound.shape != (d,):
            raise ValueError(f"{name}: expected shape ({d},), got {bound.shape}")
    outside = (p < lo) | (p > hi)
    if outside.any():
        i = int(np.flatnonzero(outside)[0])
        raise ValueError(f"params[{i}] = {float(p[i])!r} is outside its bounds [{float(lo[i])!r}, {float(hi[i])!r}]")
    return d


@dataclass
class Proposal:
    """The trial the learner asks for next: parameter ``index`` moves from ``old`` to ``new``."""

    index: int
    old: float
    new: float
    params: np.ndarray


@dataclass
class Step:
    """One finished trial, as logged."""

    index: int
    old: float
    new: float
    tactile: float
    answer: Answer | None
    score_before: float
    score_after: float
    reward: float
    bounds: tuple[float, float]


@dataclass
class HumanRewardLearner:
    """The state of a refinement run; serialisable so an interrupted session resumes.

    Args:
        params: the solution to refine (e.g. learned in simulation), shape (d,).
        lower, upper: the search bounds of each parameter (``L``, ``U``).
        min_width: a parameter is only moved while ``U - L`` is above this (2 degrees for
            angles in rad; pass an array to give times another width).
        score: the score ``S`` of the starting solution (its tactile score, typically).
        delta: ``Delta`` of Eq. 7.3.
        selection: ``random`` among the movable parameters, or ``wide``: among those whose
            width is above the average width of the movable ones.
        seed: seeds the random choices; the run is reproducible from it.
    """

    params: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    min_width: np.ndarray
    score: float
    delta: float = 1.0
    selection: Selection = "random"
    seed: int = 0
    rewards: np.ndarray = field(default=None)  # type: ignore[arg-type]
    best_params: np.ndarray = field(default=None)  # type: ignore[arg-type]
    best_score: float = field(default=None)  # type: ignore[assignment]
    history: list[Step] = field(default_factory=list)
    rng: np.random.Generator = field(default=None, repr=False)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        d = check_box(self)
        if self.selection not in ("random", "wide"):
            raise ValueError(f"selection must be 'random' or 'wide', got {self.selection!r}")
        if self.rewards is None:
            self.rewards = np.zeros(d)
        if self.best_params is None:
            self.best_params, self.best_score = self.params.copy(), self.score
        if self.rng is None:
            self.rng = np.random.default_rng(self.seed)

    @property
    def movable(self) -> np.ndarray:
        """Indices of the parameters still wider than their ``min_width``."""
        return np.flatnonzero(self.upper - self.lower > self.min_width)

    @property
    def done(self) -> bool:
        """True when no parameter can move any more (every bound is narrow)."""
        return self.movable.size == 0

    def propose(self) -> Proposal:
        """Choose one parameter and its new value (Eq. 7.1-7.2); the trial to run next.

        Raises:
            StopIteration: every bound is already narrower than its ``min_width``.
        """
        candidates = self.movable
        if candidates.size == 0:
            raise StopIteration("every parameter's bounds are narrower than min_width")
        if self.selection == "wide":
            width = (self.upper - self.lower)[candidates]
            candidates = candidates[width >= width.mean()]
        i = int(self.rng.choice(candidates))
        old = float(self.params[i])
        new = float(step(old, self.lower[i], self.upper[i], self.rewards[i], self.rng))
        trial = self.params.copy()
        trial[i] = new
        return Proposal(index=i, old=old, new=new, params=trial)

    def update(self, proposal: Proposal, tactile: float, answer: Answer | None) -> Step:
        """Take the trial's tactile score ``S_c`` and the answer (Eq. 7.3-7.6)."""
        i = proposal.index
        s_new = new_score(self.score, tactile, answer, self.delta)
        r = reward(proposal.old, proposal.new, self.score, s_new)
        bounds = cut_bounds(self.lower[i], self.upper[i], proposal.old, proposal.new, answer)
        record = Step(
            index=i,
            old=proposal.old,
            new=proposal.new,
            tactile=float(tactile),
            answer=answer,
            score_before=self.score,
            score_after=s_new,
            reward=r,
            bounds=bounds,
        )
        self.lower[i], self.upper[i] = bounds
        self.rewards[i] = r
        self.params[i] = proposal.new
        self.score = s_new
        if s_new > self.best_score:
            self.best_params, self.best_score = self.params.copy(), s_new
        self.history.append(record)
        return record

    @property
    def answers_used(self) -> int:
        """Trials that got a better/worse/equal answer."""
        return sum(1 for s in self.history if s.answer is not None)

    # -- persistence -------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """Everything needed to resume, as JSON-compatible data."""
        return {
            "params": self.params.tolist(),
            "lower": self.lower.tolist(),
            "upper": self.upper.tolist(),
            "min_width": self.min_width.tolist(),
            "score": self.score,
            "delta": self.delta,
            "selection": self.selection,
            "seed": self.seed,
            "rewards": self.rewards.tolist(),
            "best_params": self.best_params.tolist(),
            "best_score": self.best_score,
            "history": [s.__dict__ | {"bounds": list(s.bounds)} for s in self.history],
            "rng": self.rng.bit_generator.state,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> HumanRewardLearner:
        """Rebuild a learner saved with :meth:`to_dict`; it continues exactly where it was."""
        rng = np.random.default_rng()
        rng.bit_generator.state = data["rng"]
        history = [Step(**(s | {"bounds": tuple(s["bounds"])})) for s in data["history"]]
        fields = {
            k: data[k]
            for k in ("params", "lower", "upper", "min_width", "score", "delta", "selection", "seed", "best_score")
        }
        return cls(
            **fields,
            rewards=np.array(data["rewards"]),
            best_params=np.array(data["best_params"]),
            history=history,
            rng=rng,
        )

    def to_json(self) -> str:
        """:meth:`to_dict` as a JSON string."""
        return json.dumps(self.to_dict())
