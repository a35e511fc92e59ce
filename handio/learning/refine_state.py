"""A refinement session's files: its state (the resume point) and its trial log.

The state file (``refine_state.json``) is plain JSON, checked field by field on load
(:class:`RefineState`, or :class:`RepairState` for the repairing mode), and names what it
refines (:class:`SessionIdentity`: the plan file and its SHA-256, the hand, the task, the
parameter count and the learner's settings, the mode among them). A session resumed with another
plan, hand, task or settings is refused, naming each that differs: the saved bounds and values
belong to the plan they were learned on (28 values put onto a 76-parameter plan are no
refinement of it).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, ValidationError

from gist.human_reward import HumanRewardLearner
from gist.human_reward_repair import RepairLearner
from handio.config import load_json, read_bytes
from handio.errors import ConfigError
from handio.files import atomic_write

Learner = HumanRewardLearner | RepairLearner
"""Either mode's learner: the thesis's (Eq. 7.1-7.6) or the repairing one."""


class SessionIdentity(BaseModel):
    """What a session refines: a resumed session must refine the same.

    Attributes:
        plan: the parameter file, as given (for messages; a moved file is the same plan).
        plan_sha256: the SHA-256 of its bytes (what decides whether it is the same plan).
        hand: the hand's URL.
        task: the task that scores trials, if any.
        parameters: the refined parameters' count.
        settings: the learner's settings (``min_width_deg``, ``delta``, ``selection``, ``seed``).
    """

    model_config = ConfigDict(extra="forbid")

    plan: str
    plan_sha256: str
    hand: str
    task: str | None
    parameters: int
    settings: dict[str, Any]

    @classmethod
    def of(cls, plan: Path | str, hand: str, task: str | None, parameters: int, **settings: Any) -> SessionIdentity:
        """The identity of a session on ``plan`` (read here for its hash)."""
        import hashlib

        digest = hashlib.sha256(read_bytes(plan, "parameter file")).hexdigest()
        return cls(plan=str(plan), plan_sha256=digest, hand=hand, task=task, parameters=parameters, settings=settings)

    def differences(self, asked: SessionIdentity) -> list[str]:
        """What differs from ``asked``, one phrase each ("hand 'a' there, 'b' asked")."""
        out = []
        if self.plan_sha256 != asked.plan_sha256:
            out.append(
                f"plan {self.plan!r} (sha256 {self.plan_sha256[:12]}) there, {asked.plan!r} "
                f"(sha256 {asked.plan_sha256[:12]}) asked"
            )
        for name in ("hand", "task", "parameters"):
            if getattr(self, name) != getattr(asked, name):
                out.append(f"{name} {getattr(self, name)!r} there, {getattr(asked, name)!r} asked")
        for k in dict.fromkeys([*self.settings, *asked.settings]):
            a, b = self.settings.get(k, "(none)"), asked.settings.get(k, "(none)")
            if a != b:
                out.append(f"{k} {a!r} there, {b!r} asked")
        return out


class _StepBase(BaseModel):
    """What a history step of either mode records: the parameter moved, its values, the answer."""

    model_config = ConfigDict(extra="forbid")

    index: int
    old: float
    new: float
    tactile: float
    answer: Literal["better", "worse", "equal"] | None


class _Step(_StepBase):
    score_before: float
    score_after: float
    reward: float
    bounds: tuple[float, float]


class _LearnerBase(BaseModel):
    """The fields either mode's learner saves: the parameters and their search box (finite only)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    params: list[float]
    lower: list[float]
    upper: list[float]
    min_width: list[float]


class _Learner(_LearnerBase):
    """:meth:`HumanRewardLearner.to_dict`'s fields, typed (finite numbers only)."""

    score: float
    delta: float
    selection: Literal["random", "wide"]
    seed: int
    rewards: list[float]
    best_params: list[float]
    best_score: float
    history: list[_Step]
    rng: dict[str, Any]


class _StateFile(BaseModel):
    """The header both modes' state files share (the mode, identity and learner follow)."""

    model_config = ConfigDict(extra="forbid")

    format: Literal["handio-refine-state"] = "handio-refine-state"
    version: Literal[1] = 1


class RefineState(_StateFile):
    """``refine_state.json``: what the session refines and the learner's state."""

    mode: Literal["thesis"] = "thesis"
    identity: SessionIdentity | None
    learner: _Learner


class _RepairStep(_StepBase):
    judged: float | None
    stage: int | None
    kept: bool
    step: float


class _RepairLearner(_LearnerBase):
    """:meth:`RepairLearner.to_dict`'s fields, typed (finite numbers only)."""

    kind: Literal["repair"]
    influence: list[list[float]]
    steps: list[float]
    direction: list[float]
    best_params: list[float]
    flipped: list[bool]
    resting: list[bool]
    step0: float
    grow: float
    shrink: float
    patience: int | None
    max_answers: int | None
    seed: int
    score: float | None
    tactile: float
    stage: int | None
    passed: bool
    current: int | None
    anchor: list[float] | None = None  # absent in a state saved before pattern moves
    pattern: bool = False
    pattern_next: bool = False
    guard: bool = False
    retries: int = 0
    retried: int = 0
    streak: int
    improved: bool
    restarts: int
    best_score: float | None
    history: list[_RepairStep]
    rng: dict[str, Any]


class RepairState(_StateFile):
    """``refine_state.json`` of the repairing mode."""

    mode: Literal["repair"] = "repair"
    identity: SessionIdentity | None
    learner: _RepairLearner


def load_state(path: Path) -> tuple[SessionIdentity | None, Learner]:
    """Read and check a session's state (either mode's, by its ``mode``; none: the thesis's).

    Raises:
        ConfigError: unreadable, not JSON, a bad field, or a state the learner refuses (one line).
    """
    data = load_json(path, "session state")
    if isinstance(data, dict) and "format" not in data and "params" in data:
        raise ConfigError(
            f"{path}: a session of an older handio, which did not record the plan, hand and task "
            "it refines; give another --session, or --force to start this one over"
        )
    model: type[RefineState] | type[RepairState] = (
        RepairState if isinstance(data, dict) and data.get("mode") == "repair" else RefineState
    )
    try:
        state = model.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        where = ".".join(str(p) for p in err["loc"]) or "<root>"
        more = f" (and {len(exc.errors()) - 1} more)" if len(exc.errors()) > 1 else ""
        raise ConfigError(f"{path}: not a refinement state: {where}: {err['msg']}{more}") from None
    learner = state.learner
    d = len(learner.params)
    per_parameter = ("lower", "upper", "min_width", "best_params") + (
        ("rewards",) if isinstance(learner, _Learner) else ("steps", "direction", "flipped", "resting")
    )
    for name in per_parameter:
        if len(getattr(learner, name)) != d:
            raise ConfigError(
                f"{path}: not a refinement state: learner.{name} has {len(getattr(learner, name))} "
                f"values for {d} parameters"
            )
    if any(not 0 <= s.index < d for s in learner.history):
        raise ConfigError(f"{path}: not a refinement state: a step of its history moves no parameter of {d}")
    if state.identity is not None and state.identity.parameters != d:
        raise ConfigError(
            f"{path}: not a refinement state: {d} values for the {state.identity.parameters} parameters it names"
        )
    try:
        if isinstance(learner, _RepairLearner):
            return state.identity, RepairLearner.from_dict(learner.model_dump())
        return state.identity, HumanRewardLearner.from_dict(learner.model_dump())
    except (ValueError, TypeError, KeyError) as exc:
        raise ConfigError(f"{path}: not a refinement state: {exc}") from None


def state_text(identity: SessionIdentity | None, learner: Learner) -> str:
    """The state file's text for ``learner`` (either mode)."""
    data = {
        "format": "handio-refine-state",
        "version": 1,
        "mode": "repair" if isinstance(learner, RepairLearner) else "thesis",
        "identity": None if identity is None else identity.model_dump(),
        "learner": learner.to_dict(),
    }
    return json.dumps(data, allow_nan=False)


@dataclass
class SessionFiles:
    """Where a session keeps its state (resume point) and its JSON-lines trial log."""

    folder: Path

    @property
    def state(self) -> Path:
        """The learner's state after the last answer."""
        return self.folder / "refine_state.json"

    @property
    def log(self) -> Path:
        """One JSON object per trial."""
        return self.folder / "refine_log.jsonl"


def cut_log(path: Path, trials: int) -> None:
    """Keep the log's first ``trials`` lines, the ones the state has: a session killed after
    logging a trial and before saving its state would otherwise log that trial twice.
    """
    if not path.exists():
        return
    lines = read_bytes(path, "session log").splitlines(keepends=True)
    if len(lines) > trials:
        atomic_write(path, b"".join(lines[:trials]))
