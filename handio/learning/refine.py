"""The refinement session: a person (or a scripted teacher) says better / worse / equal.

This is the I/O half of thesis Chapter 7; the algorithm is :mod:`gist.human_reward`. The
session runs the starting solution once (the first "previous trial"), then loops: the learner
proposes a one-parameter change, the trial runs on any hand, the teacher compares it with the
previous trial, the learner updates. After every answer the learner's state is written
atomically and the trial appended to a JSON-lines log, so an interrupted session resumes where
it stopped, with the same random choices.

The state file (``refine_state.json``) is plain JSON, checked field by field on load
(:class:`RefineState`), and names what it refines (:class:`SessionIdentity`: the plan file and
its SHA-256, the hand, the task, the parameter count and the learner's settings). A session
resumed with another plan, hand, task or settings is refused, naming each that differs: the
saved bounds and values belong to the plan they were learned on (28 values put onto a
76-parameter plan are no refinement of it).

Keys at the terminal: ``b`` better, ``w`` worse, ``e`` equal, ``s`` skip (no answer: the tactile
score decides), ``r`` run the same trial again, ``q`` stop (resume later).
"""

from __future__ import annotations

import contextlib
import json
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal, Protocol, TextIO

import numpy as np
from pydantic import BaseModel, ConfigDict, ValidationError

from gist.human_reward import Answer, HumanRewardLearner
from handio.config import load_json, read_bytes
from handio.controller import TrialRecord
from handio.errors import ConfigError
from handio.files import atomic_write

KEYS: dict[str, str] = {"b": "better", "w": "worse", "e": "equal", "s": "skip", "r": "repeat", "q": "quit"}
PROMPT = "[b]etter [w]orse [e]qual [s]kip [r]epeat [q]uit > "


def tactile_score(record: TrialRecord) -> float:
    """``S_c`` (Sec. 7.2.4): the sum of fingertip contact levels over fingers and samples."""
    return float(sum(r.level for state in record.states for r in state.tactile.values()))


@dataclass
class TrialOutcome:
    """What one trial gave.

    Attributes:
        tactile: the tactile score ``S_c``.
        hidden: a score the learner never sees (the task's ``S_t`` in simulation), for a
            scripted teacher and for reporting; None on a real hand.
        details: short facts for the summary line (e.g. object rotation).
    """

    tactile: float
    hidden: float | None = None
    details: dict[str, Any] = field(default_factory=dict)


TrialRunner = Callable[[np.ndarray], TrialOutcome]
"""Runs the parameters on a hand and scores the trial."""


class Teacher(Protocol):
    """Who answers after each trial: a person at the terminal, or a scripted oracle."""

    def baseline(self, outcome: TrialOutcome) -> None:
        """See the first trial, the one later trials are compared with."""

    def ask(self, outcome: TrialOutcome, summary: str) -> str:
        """Return one of ``better``, ``worse``, ``equal``, ``skip``, ``repeat``, ``quit``."""


class TerminalTeacher:
    """Asks the person at the terminal, one key per answer (no Enter needed on a tty).

    Args:
        stdin: where keys come from (a tty gets cbreak mode while waiting).
        stdout: where summaries and prompts go.
    """

    def __init__(self, stdin: TextIO | None = None, stdout: TextIO | None = None) -> None:
        self.stdin = stdin or sys.stdin
        self.stdout = stdout or sys.stdout

    def baseline(self, outcome: TrialOutcome) -> None:
        """Show the starting trial."""
        self.stdout.write(f"start: tactile score S_c = {outcome.tactile:.0f} {_details(outcome)}\n")
        self.stdout.flush()

    def ask(self, outcome: TrialOutcome, summary: str) -> str:
        """Print the summary and wait for a valid key."""
        # Single keys (no Enter) on a tty; the mode is set before the prompt appears, so a key
        # typed the moment it shows is not left in a line buffer.
        with self._single_keys() as read_key:
            self.stdout.write(summary + "\n")
            while True:
                self.stdout.write(PROMPT)
                self.stdout.flush()
                key = read_key()
                if key == "":
                    self.stdout.write("\n(end of input: stopping)\n")
                    return "quit"
                if key.lower() in KEYS:
                    answer = KEYS[key.lower()]
                    self.stdout.write(f"{answer}\n")
                    return answer
                self.stdout.write(f"\n{key!r} is not one of {', '.join(KEYS)}\n")

    @contextlib.contextmanager
    def _single_keys(self) -> Iterator[Callable[[], str]]:
        try:
            fd: int | None = self.stdin.fileno()
        except (AttributeError, OSError):  # io.StringIO and other in-memory streams
            fd = None
        if fd is None or not os.isatty(fd):

            def first_char_of_line() -> str:
                line = self.stdin.readline()
                if not line:
                    return ""  # end of input
                return line.strip()[:1] or " "  # an empty line is asked again

            yield first_char_of_line
            return
        import termios
        import tty

        saved = termios.tcgetattr(fd)
        try:
            tty.setcbreak(fd)
            yield lambda: os.read(fd, 1).decode(errors="replace")
        finally:
            termios.tcsetattr(fd, termios.TCSADRAIN, saved)


class ScriptedTeacher:
    """An oracle that compares hidden scores, wrong at a given rate (for tests and benchmarks).

    Args:
        error_rate: probability that a better/worse answer comes out reversed.
        tolerance: hidden scores closer than this are "equal".
        seed: seeds the errors.
    """

    def __init__(self, error_rate: float = 0.0, tolerance: float = 1e-6, seed: int = 0) -> None:
        if not 0.0 <= error_rate <= 1.0:
            raise ValueError(f"error_rate must be in [0, 1], got {error_rate!r}")
        self.error_rate = error_rate
        self.tolerance = tolerance
        self.rng = np.random.default_rng(seed)
        self.previous: float | None = None
        self.wrong = 0

    def baseline(self, outcome: TrialOutcome) -> None:
        """Remember the starting trial's hidden score."""
        self.previous = _hidden(outcome)

    def ask(self, outcome: TrialOutcome, summary: str) -> str:
        """Compare with the previous trial's hidden score."""
        current = _hidden(outcome)
        assert self.previous is not None, "baseline() first"
        diff, self.previous = current - self.previous, current
        if abs(diff) <= self.tolerance:
            return "equal"
        truth = "better" if diff > 0 else "worse"
        if self.rng.random() < self.error_rate:
            self.wrong += 1
            return "worse" if truth == "better" else "better"
        return truth


def _hidden(outcome: TrialOutcome) -> float:
    if outcome.hidden is None:
        raise ValueError("a scripted teacher needs TrialOutcome.hidden (a score to compare)")
    return outcome.hidden


def _details(outcome: TrialOutcome) -> str:
    return " ".join(f"{k}={v}" for k, v in outcome.details.items())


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


class _Step(BaseModel):
    model_config = ConfigDict(extra="forbid")

    index: int
    old: float
    new: float
    tactile: float
    answer: Literal["better", "worse", "equal"] | None
    score_before: float
    score_after: float
    reward: float
    bounds: tuple[float, float]


class _Learner(BaseModel):
    """:meth:`HumanRewardLearner.to_dict`'s fields, typed (finite numbers only)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    params: list[float]
    lower: list[float]
    upper: list[float]
    min_width: list[float]
    score: float
    delta: float
    selection: Literal["random", "wide"]
    seed: int
    rewards: list[float]
    best_params: list[float]
    best_score: float
    history: list[_Step]
    rng: dict[str, Any]


class RefineState(BaseModel):
    """``refine_state.json``: what the session refines and the learner's state."""

    model_config = ConfigDict(extra="forbid")

    format: Literal["handio-refine-state"] = "handio-refine-state"
    version: Literal[1] = 1
    identity: SessionIdentity | None
    learner: _Learner


def _load_state(path: Path) -> tuple[SessionIdentity | None, HumanRewardLearner]:
    """Read and check a session's state.

    Raises:
        ConfigError: unreadable, not JSON, a bad field, or a state the learner refuses (one line).
    """
    data = load_json(path, "session state")
    if isinstance(data, dict) and "format" not in data and "params" in data:
        raise ConfigError(
            f"{path}: a session of an older handio, which did not record the plan, hand and task "
            "it refines; give another --session, or --force to start this one over"
        )
    try:
        state = RefineState.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        where = ".".join(str(p) for p in err["loc"]) or "<root>"
        more = f" (and {len(exc.errors()) - 1} more)" if len(exc.errors()) > 1 else ""
        raise ConfigError(f"{path}: not a refinement state: {where}: {err['msg']}{more}") from None
    learner = state.learner
    d = len(learner.params)
    for name in ("lower", "upper", "min_width", "rewards", "best_params"):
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
        return state.identity, HumanRewardLearner.from_dict(learner.model_dump())
    except (ValueError, TypeError, KeyError) as exc:
        raise ConfigError(f"{path}: not a refinement state: {exc}") from None


def _state_text(identity: SessionIdentity | None, learner: HumanRewardLearner) -> str:
    data = {
        "format": "handio-refine-state",
        "version": 1,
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


def run_session(
    learner: HumanRewardLearner,
    run_trial: TrialRunner,
    teacher: Teacher,
    folder: Path,
    *,
    names: Sequence[str] | None = None,
    angle: Sequence[bool] | None = None,
    max_trials: int | None = None,
    out: TextIO | None = None,
    identity: SessionIdentity | None = None,
    force: bool = False,
) -> HumanRewardLearner:
    """Run (or resume) a refinement session until the bounds are narrow, ``max_trials``, or quit.

    Args:
        learner: the starting learner; ignored when ``folder`` holds a saved state (resume).
        run_trial: runs a parameter vector on the hand and scores it.
        teacher: who answers.
        folder: where the state and the log live.
        names: a label per parameter for the summaries.
        angle: per parameter, True if it is an angle in rad (shown in degrees).
        max_trials: stop after this many answered or skipped trials in this call.
        out: where progress lines go (default stdout).
        identity: what the session refines, saved with the state; a resumed session must
            refine the same (None: not checked, for callers that keep their own).
        force: start over, discarding a saved state and log.

    Returns:
        The learner in its final state (``best_params`` is the refined solution).

    Raises:
        ConfigError: a saved state that is bad, of an older handio, or of another plan, hand,
            task or settings (the message names each that differs); checked before any trial.
    """
    out = out or sys.stdout
    files = SessionFiles(Path(folder))
    files.folder.mkdir(parents=True, exist_ok=True)
    if force:
        files.state.unlink(missing_ok=True)
        files.log.unlink(missing_ok=True)
    if files.state.exists():
        saved, learner = _load_state(files.state)
        if identity is not None:
            differ = ["the saved state records no plan, hand or task"] if saved is None else saved.differences(identity)
            if differ:
                raise ConfigError(
                    f"{files.state}: the session refines another run: {'; '.join(differ)}; give "
                    "another --session, or --force to start this one over"
                )
        identity = saved if identity is None else identity
        _cut_log(files.log, len(learner.history))
        out.write(f"resuming after {len(learner.history)} trials (score S = {learner.score:.1f})\n")
        teacher.baseline(run_trial(learner.params))
    else:
        if files.log.exists():  # the state is saved before the first trial is logged
            raise ConfigError(
                f"{files.log}: a session log without its state ({files.state.name}); give another "
                "--session, or --force to start this one over"
            )
        start = run_trial(learner.params)
        learner.score = learner.best_score = start.tactile
        teacher.baseline(start)
        atomic_write(files.state, _state_text(identity, learner))
    d = learner.params.shape[0]
    names = list(names) if names is not None else [f"p{i}" for i in range(d)]
    angle = list(angle) if angle is not None else [False] * d

    trials = 0
    while not learner.done and (max_trials is None or trials < max_trials):
        proposal = learner.propose()
        i = proposal.index
        unit, scale = ("deg", np.degrees(1.0)) if angle[i] else ("", 1.0)
        while True:
            outcome = run_trial(proposal.params)
            summary = (
                f"trial {len(learner.history) + 1}: {names[i]} {proposal.old * scale:+.2f} -> "
                f"{proposal.new * scale:+.2f} {unit} (bounds {learner.lower[i] * scale:+.2f}.."
                f"{learner.upper[i] * scale:+.2f}); tactile S_c = {outcome.tactile:.0f} "
                f"(previous S = {learner.score:.1f}) {_details(outcome)}"
            )
            answer = teacher.ask(outcome, summary)
            if answer != "repeat":
                break
        if answer == "quit":
            out.write(f"stopped; resume with the same command (state in {files.state})\n")
            # The state on disk predates this proposal, so a resume proposes it again.
            return learner
        given: Answer | None = None if answer == "skip" else answer  # type: ignore[assignment]
        step = learner.update(proposal, outcome.tactile, given)
        entry = asdict(step) | {"name": names[i], "hidden": outcome.hidden, "details": outcome.details}
        with files.log.open("a", encoding="utf-8") as log:
            log.write(json.dumps(entry) + "\n")
        atomic_write(files.state, _state_text(identity, learner))
        out.write(
            f"  trial {len(learner.history)}: {names[i]} {answer}; S {step.score_before:.1f} -> "
            f"{step.score_after:.1f} (best {learner.best_score:.1f}) {_details(outcome)}\n"
        )
        out.flush()
        trials += 1
    if learner.done:
        out.write(f"done: every bound is narrower than its width limit after {len(learner.history)} trials\n")
    return learner


def _cut_log(path: Path, trials: int) -> None:
    """Keep the log's first ``trials`` lines, the ones the state has: a session killed after
    logging a trial and before saving its state would otherwise log that trial twice.
    """
    if not path.exists():
        return
    lines = read_bytes(path, "session log").splitlines(keepends=True)
    if len(lines) > trials:
        atomic_write(path, b"".join(lines[:trials]))
