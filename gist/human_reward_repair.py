"""Refinement that repairs: the default mode of ``handio refine`` (thesis Chapter 7, extended).

Eq. 7.1-7.6 (:mod:`gist.human_reward`, the thesis's mode) draw each step at random within the
bounds and cut the bounds only on ``better`` or ``worse``; on a plan that fails a stage the
answers are mostly ``equal`` (the task score sits on a plateau), nothing narrows, and the
session never ends. This mode keeps the thesis's protocol (one parameter per trial, a person
answering better / worse / equal, about ``7 d_m`` answers) and changes how the answers are used:

- the parameter is drawn among those that act on the failing stage (:func:`stage_influence`);
- the trial is compared with the kept plan, and only ``better`` changes the kept plan; where
  trials are scored, not a trial whose ``S_t`` is below the kept plan's (a slip of the person
  would otherwise move the reference down, and every later answer with it);
- each parameter's step grows after ``better``; after ``worse`` or ``equal`` its next move goes
  the other way at half the step (Rosenbrock's rule); ``equal`` twice rests the parameter;
- with ``pattern``, after a ``better`` that leaves the kept plan changed in two parameters or
  more since the last pattern base, the next trial moves all of them together along that summed
  change (a Hooke-Jeeves pattern move);
- the session ends by itself (:attr:`RepairLearner.stop_reason`);
- the plan returned is the kept plan with the best ``S_t`` where trials are scored.

Pure: the caller runs the trials and asks the person (see :mod:`handio.learning.refine`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar, Literal

import numpy as np

from gist.human_reward import Answer, Proposal, check_box

# The repairing mode: a step-adapting coordinate search on the person's answers


Mode = Literal["repair", "thesis"]
MODES: tuple[Mode, ...] = ("repair", "thesis")


def stage_influence(starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """How much of each stage a parameter's motion acts on: shape (stages, parameters), in [0, 1].

    A motion starting at normalised time ``s`` acts on stage ``k`` (its samples from ``e_{k-1}``
    to ``e_k``) for the share ``(e_k - s) / (e_k - e_{k-1})`` of it, clipped to [0, 1]: a
    motion that starts before the stage moves every sample the stage's check reads, one that
    starts after its checkpoint none. This is the sensitivity a stage's failure can have to a
    parameter before any answer has come in (Sec. 7.2.5 moves "the finger that is related").

    Args:
        starts: each parameter's motion start, normalised trial time.
        ends: each stage's checking moment, normalised trial time, increasing.
    """
    ends = np.asarray(ends, dtype=float)
    begins = np.concatenate(([0.0], ends[:-1]))
    span = np.maximum(ends - begins, 1e-9)
    share = (ends[:, None] - np.asarray(starts, dtype=float)[None, :]) / span[:, None]
    return np.clip(share, 0.0, 1.0)


@dataclass
class RepairStep:
    """One finished trial of :class:`RepairLearner`, as logged.

    ``judged`` is the trial's task score ``S_t`` where trials are scored (None on a hand that
    cannot observe its object); ``kept`` whether the trial's plan became the one compared with.
    """

    index: int
    old: float
    new: float
    tactile: float
    answer: Answer | None
    judged: float | None
    stage: int | None
    kept: bool
    step: float


@dataclass
class RepairLearner:
    """Refinement that repairs: one parameter per trial, its step adapted to the answers.

    Each trial changes one parameter of the kept plan and is compared with the kept plan
    (not with the last trial: a rejected trial is no reference). ``better`` keeps the change,
    grows that parameter's step by ``grow`` and moves it again the same way; ``worse`` or
    ``equal`` drops it, and that parameter's next move goes the other way at ``shrink`` times
    the step (Rosenbrock's rule); two ``equal`` in a row on one parameter rest it (the stage
    does not feel it) until another stage fails. The parameter is drawn among those acting on
    the kept plan's failing stage, weighted by :func:`stage_influence`.

    When no parameter can move any more (each step below ``min_width`` or resting) the steps
    start over from the kept plan: at the first step after a round that brought a ``better``,
    at twice the previous start after a round without one (``retries`` times: the changes were
    too small to be seen).

    Pattern moves (``pattern``, Hooke and Jeeves 1961): ``anchor`` is the kept plan where the
    last pattern began; once a ``better`` leaves the kept plan changed from it in two parameters
    or more, the next trial adds the whole change ``kept - anchor`` to the kept plan at once. A
    ``better`` on it keeps it and repeats the same change from there (the anchor moves to the
    plan before it); ``worse`` or ``equal`` drops it and starts a new pattern at the kept plan.

    The session ends by itself: when the kept plan passes every stage, when no parameter can
    move after a round without ``better`` and no retry is left, after ``patience`` answers ``equal`` in a
    row, or after ``max_answers`` answers. The returned plan (``best_params``) is the kept
    plan with the highest ``S_t`` (the later one on a tie), so where trials are scored it is
    never worse than the start by ``S_t``; without scores it is the kept plan. With ``guard``
    the kept plan's ``S_t`` never falls, so the returned plan is the last kept one.

    Args:
        params: the solution to refine, shape (d,).
        lower, upper: bounds of each parameter.
        min_width: the smallest step worth a trial (2 degrees for angles, Sec. 7.2.1).
        influence: (stages, d) weights from :func:`stage_influence`; None: every parameter alike.
        step0: the first step of each parameter, as a share of its bound width (chosen on
            another scene than the one reported, docs/refinement.md).
        grow, shrink: the step's factors after ``better`` and after ``worse`` or ``equal``.
        patience: ``equal`` answers in a row that end the session (None: ``d``): the person
            sees no difference whatever moves.
        max_answers: answers that end the session (None: ``7 d``, the thesis's bound, Sec. 7.2.5).
        seed: seeds the choice of parameter.
        pattern: make pattern moves (False: one parameter per trial only).
        guard: where trials are scored, keep no trial whose ``S_t`` is below the kept plan's,
            whatever the answer (False: the answer alone decides).
        retries: rounds without ``better`` that start the steps over at twice the first step
            (``retried`` counts them) before the session ends.
    """

    params: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    min_width: np.ndarray
    influence: np.ndarray | None = None
    step0: float = 0.1
    grow: float = 2.0
    shrink: float = 0.5
    patience: int | None = None
    max_answers: int | None = None
    seed: int = 0
    pattern: bool = False
    guard: bool = True
    retries: int = 2
    retried: int = 0
    score: float | None = None
    tactile: float = 0.0
    stage: int | None = None
    passed: bool = False
    steps: np.ndarray = field(default=None)  # type: ignore[arg-type]
    direction: np.ndarray = field(default=None)  # type: ignore[arg-type]
    flipped: np.ndarray = field(default=None)  # type: ignore[arg-type]
    resting: np.ndarray = field(default=None)  # type: ignore[arg-type]
    current: int | None = None
    anchor: np.ndarray = field(default=None)  # type: ignore[arg-type]
    pattern_next: bool = False
    streak: int = 0
    improved: bool = False
    restarts: int = 0
    best_params: np.ndarray = field(default=None)  # type: ignore[arg-type]
    best_score: float | None = None
    history: list[RepairStep] = field(default_factory=list)
    rng: np.random.Generator = field(default=None, repr=False)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        d = check_box(self)
        if self.influence is None:
            self.influence = np.ones((1, d))
        self.influence = np.array(self.influence, dtype=float)
        if self.influence.ndim != 2 or self.influence.shape[1] != d:
            raise ValueError(f"influence: expected shape (stages, {d}), got {self.influence.shape}")
        if not (0.0 < self.step0 <= 1.0 and self.grow >= 1.0 and 0.0 < self.shrink < 1.0):
            raise ValueError(
                f"need 0 < step0 <= 1, grow >= 1, 0 < shrink < 1; got {self.step0}, {self.grow}, {self.shrink}"
            )
        if self.steps is None:
            self.steps = self.step0 * (self.upper - self.lower)
        # A one-sided parameter first moves into its room; a two-sided one first grows its change.
        if self.direction is None:
            self.direction = np.where(self.upper - self.params >= self.params - self.lower, 1.0, -1.0)
        if self.flipped is None:
            self.flipped = np.zeros(d, dtype=bool)
        if self.resting is None:
            self.resting = np.zeros(d, dtype=bool)
        if self.best_params is None:
            self.best_params = self.params.copy()
        if self.anchor is None:
            self.anchor = self.params.copy()
        if self.rng is None:
            self.rng = np.random.default_rng(self.seed)

    # -- the session's view --------------------------------------------------------------------
    def start(self, tactile: float, judged: float | None, stage: int | None, passed: bool) -> None:
        """Take the starting trial: the first kept plan."""
        self.tactile, self.score, self.stage, self.passed = float(tactile), judged, stage, passed
        self.best_params, self.best_score = self.params.copy(), judged

    def _room(self, i: int, direction: float) -> bool:
        """Parameter ``i`` can move at least ``min_width`` in ``direction``."""
        room = self.upper[i] - self.params[i] if direction > 0 else self.params[i] - self.lower[i]
        return bool(room >= self.min_width[i])

    @property
    def movable(self) -> np.ndarray:
        """Indices of the parameters whose step is still worth a trial."""
        room = np.maximum(self.upper - self.params, self.params - self.lower)
        ok = (self.steps >= self.min_width) & (room >= self.min_width) & ~self.resting
        return np.flatnonzero(ok)

    @property
    def answers_used(self) -> int:
        """Trials that got a better/worse/equal answer."""
        return sum(1 for s in self.history if s.answer is not None)

    @property
    def stop_reason(self) -> str | None:
        """Why the session is over, or None while it goes on."""
        d = self.params.shape[0]
        if self.passed:
            return "the kept plan passes every stage"
        if self.movable.size == 0:
            return f"no parameter's step is worth a trial any more ({self.restarts} restarts)"
        if self.streak >= (self.patience if self.patience is not None else d):
            return f"{self.streak} answers 'equal' in a row"
        if self.answers_used >= (self.max_answers if self.max_answers is not None else 7 * d):
            return f"{self.answers_used} answers, the thesis's bound of about 7 d_m"
        return None

    @property
    def done(self) -> bool:
        """True when the session should end (:attr:`stop_reason`)."""
        return self.stop_reason is not None

    def _weights(self, candidates: np.ndarray) -> np.ndarray:
        rows = self.influence
        assert rows is not None  # set in __post_init__
        k = min(self.stage if self.stage is not None else 0, rows.shape[0] - 1)
        w = rows[k, candidates] if self.stage is not None or rows.shape[0] == 1 else rows[:, candidates].max(axis=0)
        return w if w.sum() > 0 else np.ones(candidates.size)

    def propose(self) -> Proposal:
        """The parameter to move and its new value: the one followed, else one drawn by influence.

        Raises:
            StopIteration: the session is over (:attr:`stop_reason`).
        """
        reason = self.stop_reason
        if reason is not None:
            raise StopIteration(reason)
        if self.pattern_next:
            change = self.params - self.anchor
            trial = np.clip(self.params + change, self.lower, self.upper)
            i = int(np.argmax(np.abs(trial - self.params)))  # the largest change names the trial
            return Proposal(index=i, old=float(self.params[i]), new=float(trial[i]), params=trial)
        candidates = self.movable
        if self.current is not None and self.current in candidates:
            i = self.current
        else:
            w = self._weights(candidates)
            i = int(self.rng.choice(candidates, p=w / w.sum()))
        old = float(self.params[i])
        if not self._room(i, self.direction[i]):  # at its bound: the other way is the only way
            self.direction[i] = -self.direction[i]
        new = float(np.clip(old + self.direction[i] * self.steps[i], self.lower[i], self.upper[i]))
        trial = self.params.copy()
        trial[i] = new
        return Proposal(index=i, old=old, new=new, params=trial)

    def update(
        self,
        proposal: Proposal,
        tactile: float,
        answer: Answer | None,
        judged: float | None = None,
        stage: int | None = None,
        passed: bool = False,
    ) -> RepairStep:
        """Take the answer on a trial (compared with the kept plan) and adapt.

        Args:
            proposal: the trial's change.
            tactile: its tactile score ``S_c``; decides when there is no answer.
            answer: better / worse / equal, or None.
            judged: its ``S_t`` where the trial is scored, else None.
            stage: its first failed stage (None: passed or not known).
            passed: it passed every stage.
        """
        i = proposal.index
        given = answer
        if given is None:
            given = "better" if tactile > self.tactile else "worse" if tactile < self.tactile else "equal"
        kept = given == "better" and not self._falls(judged)
        if self.pattern_next:
            return self._update_pattern(proposal, tactile, answer, given, judged, stage, passed)
        if kept:
            if stage != self.stage:  # another stage fails now: what rested may matter to it
                self.resting[:] = False
            self.params[i] = proposal.new
            self.tactile, self.score, self.stage, self.passed = float(tactile), judged, stage, passed
            self.steps[i] = min(self.steps[i] * self.grow, self.upper[i] - self.lower[i])
            self.flipped[i], self.current, self.streak, self.improved = False, i, 0, True
            if judged is None or self.best_score is None or judged >= self.best_score:
                self.best_params, self.best_score = self.params.copy(), judged
            self.pattern_next = self.pattern and int(np.count_nonzero(self.params != self.anchor)) >= 2
        else:
            # Rosenbrock's rule: the other way next time, at a smaller step; the next trial moves
            # another parameter. Two 'equal' in a row on one parameter: the stage does not feel it.
            self.streak = self.streak + 1 if given == "equal" else 0
            if given == "equal" and self.flipped[i]:
                self.resting[i] = True
            self.flipped[i] = given == "equal"
            self.direction[i] = -self.direction[i]
            self.steps[i] *= self.shrink
            self.current = None
        if self.movable.size == 0 and (self.improved or self.retried < self.retries):
            # Every step has shrunk below min_width since the last 'better': start the steps
            # over from the kept plan (a restart). After a round without 'better' the small
            # changes were not felt: start over at twice the first step, ``retries`` times.
            self.retried += not self.improved
            self.restarts += 1
            self.steps = min(1.0, self.step0 * 2.0**self.retried) * (self.upper - self.lower)
            self.resting[:], self.flipped[:], self.improved = False, False, False
        record = RepairStep(
            index=i,
            old=proposal.old,
            new=proposal.new,
            tactile=float(tactile),
            answer=answer,
            judged=judged,
            stage=stage,
            kept=kept,
            step=float(self.steps[i]),
        )
        self.history.append(record)
        return record

    def _falls(self, judged: float | None) -> bool:
        """With ``guard``: the trial's ``S_t`` is below the kept plan's, so a ``better`` on it is
        not taken (the answer was a slip, or the person saw what the task's check does not).
        """
        return self.guard and judged is not None and self.score is not None and judged < self.score

    def _update_pattern(
        self,
        proposal: Proposal,
        tactile: float,
        answer: Answer | None,
        given: Answer,
        judged: float | None,
        stage: int | None,
        passed: bool,
    ) -> RepairStep:
        """Take the answer on a pattern move (:meth:`update`): the steps are left as they were."""
        self.pattern_next = False
        kept = given == "better" and not self._falls(judged)
        if kept:
            if stage != self.stage:
                self.resting[:] = False
            self.anchor = self.params.copy()
            self.params = np.array(proposal.params, dtype=float)
            self.tactile, self.score, self.stage, self.passed = float(tactile), judged, stage, passed
            self.streak, self.improved, self.current = 0, True, None
            if judged is None or self.best_score is None or judged >= self.best_score:
                self.best_params, self.best_score = self.params.copy(), judged
            self.pattern_next = bool(np.any(self.params != self.anchor))
        else:
            self.anchor = self.params.copy()
            self.streak = self.streak + 1 if given == "equal" else 0
        record = RepairStep(
            index=proposal.index,
            old=proposal.old,
            new=proposal.new,
            tactile=float(tactile),
            answer=answer,
            judged=judged,
            stage=stage,
            kept=kept,
            step=float(self.steps[proposal.index]),
        )
        self.history.append(record)
        return record

    # -- persistence -------------------------------------------------------------------------
    _ARRAYS: ClassVar[tuple[str, ...]] = (
        "params",
        "lower",
        "upper",
        "min_width",
        "influence",
        "steps",
        "direction",
        "best_params",
        "anchor",
    )
    _FLAGS: ClassVar[tuple[str, ...]] = ("flipped", "resting")
    _SCALARS: ClassVar[tuple[str, ...]] = (
        "step0",
        "grow",
        "shrink",
        "patience",
        "max_answers",
        "seed",
        "pattern",
        "pattern_next",
        "guard",
        "retries",
        "retried",
        "score",
        "tactile",
        "stage",
        "passed",
        "current",
        "streak",
        "improved",
        "restarts",
        "best_score",
    )

    def to_dict(self) -> dict[str, Any]:
        """Everything needed to resume, as JSON-compatible data."""
        out: dict[str, Any] = {"kind": "repair"}
        out |= {k: getattr(self, k).tolist() for k in self._ARRAYS + self._FLAGS}
        out |= {k: getattr(self, k) for k in self._SCALARS}
        out["history"] = [s.__dict__.copy() for s in self.history]
        out["rng"] = self.rng.bit_generator.state
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RepairLearner:
        """Rebuild a learner saved with :meth:`to_dict`; it continues exactly where it was."""
        rng = np.random.default_rng()
        rng.bit_generator.state = data["rng"]
        # A state saved before pattern moves existed has no anchor: it resumes without them.
        data = {"pattern": False, "pattern_next": False, "guard": False, "retries": 0, "retried": 0} | data
        data["anchor"] = data["params"] if data.get("anchor") is None else data["anchor"]
        arrays: dict[str, Any] = {k: np.array(data[k], dtype=float) for k in cls._ARRAYS}
        flags: dict[str, Any] = {k: np.array(data[k], dtype=bool) for k in cls._FLAGS}
        scalars: dict[str, Any] = {k: data[k] for k in cls._SCALARS}
        history = [RepairStep(**s) for s in data["history"]]
        return cls(**arrays, **flags, **scalars, history=history, rng=rng)
