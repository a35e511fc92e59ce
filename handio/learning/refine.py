"""The refinement session: a person (or a scripted teacher) says better / worse / equal.

This is the I/O half of thesis Chapter 7; the algorithms are :mod:`gist.human_reward_repair`
(the default, repairing mode) and :mod:`gist.human_reward` (the thesis's mode, Eq. 7.1-7.6).
The session runs the starting solution once, then loops: the learner proposes a one-parameter
change, the trial runs on any hand, the teacher compares it with the reference trial (the
previous trial in the thesis's mode, the kept plan when repairing), the learner updates. After
every answer the learner's state is written atomically (:mod:`handio.learning.refine_state`) and
the trial appended to a JSON-lines log, so an interrupted session resumes where it stopped, with
the same random choices. Where trials are scored, the start's and each trial's ``S_t`` are
printed on the learning's scale (``S_t 22.43/41``).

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
from typing import Any, Protocol, TextIO

import numpy as np

from gist.human_reward import Answer
from gist.human_reward_repair import RepairLearner
from handio.controller import TrialRecord
from handio.errors import ConfigError
from handio.files import atomic_write
from handio.learning.refine_state import (  # noqa: F401 - the session's public names
    Learner,
    RefineState,
    RepairState,
    SessionFiles,
    SessionIdentity,
    cut_log,
    load_state,
    state_text,
)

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
        hidden: the task's ``S_t`` (Eq. 6.4, on the learning's scale) where the trial is scored
            (a simulator, or a hand that observes its object); None on a real hand. The thesis's
            mode never reads it; the repairing mode keeps the kept plan with the best of it.
        details: short facts for the summary line (e.g. stages passed).
        closeness: how near the failing stage came to its criteria (:attr:`gist.learn.Score.closeness`).
        stage: the first failed stage, None when every stage passed or the trial is not scored.
        passed: every stage passed.
        max_score: the largest ``S_t`` (``d_m + 1``), for the printed scale.
    """

    tactile: float
    hidden: float | None = None
    details: dict[str, Any] = field(default_factory=dict)
    closeness: float | None = None
    stage: int | None = None
    passed: bool = False
    max_score: float | None = None


TrialRunner = Callable[[np.ndarray], TrialOutcome]
"""Runs the parameters on a hand and scores the trial."""


class Teacher(Protocol):
    """Who answers after each trial: a person at the terminal, or a scripted oracle."""

    def baseline(self, outcome: TrialOutcome, label: str = "start") -> None:
        """See the trial the next answers compare with (``label``: ``start`` for the first)."""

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

    def baseline(self, outcome: TrialOutcome, label: str = "start") -> None:
        """Show the trial the next answers compare with."""
        self.stdout.write(f"{label}: tactile score S_c = {outcome.tactile:.0f} {_details(outcome)}\n")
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


ORACLE_CLOSENESS = 1e-3
"""The smallest change of a failing stage's closeness the oracle sees (about a tenth of a degree
of rotation per checked sample on a 90-degree stage): ``--oracle-sees closeness``."""


class ScriptedTeacher:
    """An oracle that compares hidden scores, wrong at a given rate (for tests and benchmarks).

    Args:
        error_rate: probability that a better/worse answer comes out reversed.
        tolerance: hidden scores closer than this are "equal".
        seed: seeds the errors.
        closeness_tolerance: None: the oracle sees only ``S_t``. A number: on a tie of ``S_t``
            it sees how near the failing stage came (:attr:`TrialOutcome.closeness`: the rod
            turned further, a fingertip came closer), where the two differ by more than this,
            as a person watching the trial would; Eq. 6.3's samples are binary, so ``S_t`` alone
            is "equal" for most changes of a plan that fails a stage.
    """

    def __init__(
        self, error_rate: float = 0.0, tolerance: float = 1e-6, seed: int = 0, closeness_tolerance: float | None = None
    ) -> None:
        if not 0.0 <= error_rate <= 1.0:
            raise ValueError(f"error_rate must be in [0, 1], got {error_rate!r}")
        self.error_rate = error_rate
        self.tolerance = tolerance
        self.closeness_tolerance = closeness_tolerance
        self.rng = np.random.default_rng(seed)
        self.previous: TrialOutcome | None = None
        self.wrong = 0

    def baseline(self, outcome: TrialOutcome, label: str = "start") -> None:
        """Remember the trial the next answer compares with."""
        _hidden(outcome)
        self.previous = outcome

    def ask(self, outcome: TrialOutcome, summary: str) -> str:
        """Compare with the previous (or the reference) trial's hidden score."""
        assert self.previous is not None, "baseline() first"
        previous, self.previous = self.previous, outcome
        diff = _hidden(outcome) - _hidden(previous)
        if abs(diff) <= self.tolerance:
            near = (outcome.closeness or 0.0) - (previous.closeness or 0.0)
            if self.closeness_tolerance is None or abs(near) <= self.closeness_tolerance:
                return "equal"
            diff = near
        truth = "better" if diff > 0 else "worse"
        if self.rng.random() < self.error_rate:
            self.wrong += 1
            return "worse" if truth == "better" else "better"
        return truth


def _hidden(outcome: TrialOutcome) -> float:
    if outcome.hidden is None:
        raise ValueError("a scripted teacher needs TrialOutcome.hidden (a score to compare)")
    return outcome.hidden


def score_text(outcome: TrialOutcome) -> str:
    """``S_t 22.43/41`` (the learning's scale, as ``handio learn`` prints it), or '' unscored."""
    if outcome.hidden is None:
        return ""
    of = f"/{outcome.max_score:.0f}" if outcome.max_score is not None else ""
    return f"S_t {outcome.hidden:.2f}{of}"


def _details(outcome: TrialOutcome) -> str:
    return " ".join(
        [score_text(outcome)] * (outcome.hidden is not None) + [f"{k}={v}" for k, v in outcome.details.items()]
    )


def run_session(
    learner: Learner,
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
) -> Learner:
    """Run (or resume) a refinement session until the learner is done, ``max_trials``, or quit.

    Args:
        learner: the starting learner (either mode); ignored when ``folder`` holds a saved
            state (resume).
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
        saved, learner = load_state(files.state)
        if identity is not None:
            differ = ["the saved state records no plan, hand or task"] if saved is None else saved.differences(identity)
            if differ:
                raise ConfigError(
                    f"{files.state}: the session refines another run: {'; '.join(differ)}; give "
                    "another --session, or --force to start this one over"
                )
        identity = saved if identity is None else identity
        cut_log(files.log, len(learner.history))
        score = f"{learner.score:.1f}" if learner.score is not None else "unscored"
        out.write(f"resuming after {len(learner.history)} trials (score S = {score})\n")
        # Either mode's reference is its current parameters: the last trial, or the kept plan.
        reference = run_trial(learner.params)
        teacher.baseline(reference)
    else:
        if files.log.exists():  # the state is saved before the first trial is logged
            raise ConfigError(
                f"{files.log}: a session log without its state ({files.state.name}); give another "
                "--session, or --force to start this one over"
            )
        start = run_trial(learner.params)
        if isinstance(learner, RepairLearner):
            learner.start(start.tactile, start.hidden, start.stage, start.passed)
        else:
            learner.score = learner.best_score = start.tactile
        if start.hidden is not None:
            out.write(f"start: {score_text(start)} ({start.details.get('stages', '')} stages)\n")
        reference = start
        teacher.baseline(start)
        atomic_write(files.state, state_text(identity, learner))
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
                f"{learner.upper[i] * scale:+.2f}); tactile S_c = {outcome.tactile:.0f} {_details(outcome)}"
            )
            answer = teacher.ask(outcome, summary)
            if answer != "repeat":
                break
        if answer == "quit":
            out.write(f"stopped; resume with the same command (state in {files.state})\n")
            # The state on disk predates this proposal, so a resume proposes it again.
            return learner
        given: Answer | None = None if answer == "skip" else answer  # type: ignore[assignment]
        if isinstance(learner, RepairLearner):
            step: Any = learner.update(
                proposal, outcome.tactile, given, judged=outcome.hidden, stage=outcome.stage, passed=outcome.passed
            )
            if step.kept:
                reference = outcome
            else:  # the next trial is compared with the kept plan, not with this one
                teacher.baseline(reference, "compare with the kept plan")
            verdict = f"{'kept' if step.kept else 'dropped'}, step {step.step * scale:.2f} {unit}"
        else:
            step = learner.update(proposal, outcome.tactile, given)
            verdict = f"S {step.score_before:.1f} -> {step.score_after:.1f} (best {learner.best_score:.1f})"
        entry = asdict(step) | {
            "name": names[i],
            "hidden": outcome.hidden,
            "closeness": outcome.closeness,
            "details": outcome.details,
        }
        with files.log.open("a", encoding="utf-8") as log:
            log.write(json.dumps(entry) + "\n")
        atomic_write(files.state, state_text(identity, learner))
        out.write(f"  trial {len(learner.history)}: {names[i]} {answer}; {verdict} {_details(outcome)}\n")
        out.flush()
        trials += 1
    if isinstance(learner, RepairLearner) and learner.done:
        out.write(f"done after {len(learner.history)} trials: {learner.stop_reason}\n")
    elif learner.done:
        out.write(f"done: every bound is narrower than its width limit after {len(learner.history)} trials\n")
    return learner
