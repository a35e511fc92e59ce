"""Running gist-guided babbling learning on a hand: trials, executors, logs, checkpoints.

The thin runner of STYLE §16: :mod:`gist.params` and :mod:`gist.learn` are pure; this module
turns a parameter vector into a :class:`~handio.controller.TrialPlan`, streams it on any
:class:`~handio.interface.HandInterface` opened from a URL (``mujoco://cylinder`` here, the same
code on ``shadow-can://...``), checks each stage against the task's state-action gist while the
trial runs and stops at the first failed stage (:class:`gist.state.StageChecker`), and scores it
(Eq. 6.3-6.4).

Trials run through any :class:`concurrent.futures.Executor`: a process pool on the local cores
by default, or a Dask cluster's executor for labs that outgrow one machine::

    from distributed import Client
    client = Client("tcp://scheduler:8786")          # or Client(LocalCluster(n_workers=8))
    run_learning(setup, optimizer, client.get_executor(), out_dir)

Every worker opens its own hand once (a process-level cache), so a trial costs only a reset.
A run writes to its folder: ``log.jsonl`` (one JSON object per batch of trials),
``checkpoint.json`` (the optimiser's state as plain data, at most every few seconds and after the
last batch; a run resumes from it to the same result, :mod:`handio.learning.checkpoint`),
``best_plan.yaml`` (the learned parameters, playable with ``handio sim SCENE --play``) and
``best.json`` (the vector, its score and the parameter names).
"""

from __future__ import annotations

import io
import json
import math
import sys
import time
from collections.abc import Iterator, Sequence
from concurrent.futures import Executor
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Protocol, TextIO, runtime_checkable

import numpy as np
import yaml

from gist.action import ActionGist
from gist.learn import Optimizer, Score, SearchProblem, single_checkpoint_score, staged_score
from gist.params import (
    GloveToRobotMap,
    ParameterSpace,
    RobotJoints,
    build_parameter_space,
    select_motions,
)
from gist.state import StageChecker, StateActionGist
from handio.config import config_path, load_yaml
from handio.controller import MotionCommand, TrialPlan, TrialRecord, stream_trial
from handio.errors import ConfigError
from handio.files import atomic_write, check_output
from handio.interface import HandInterface, WorldObserver
from handio.learning.checkpoint import (
    CHECKPOINT,
    LEARNING_PACKAGES,  # noqa: F401 - re-exported: handio.learning's public names
    LOG,
    RunState,
    agreeing_log,
    check_run_folder,
    check_same_run,
    checkpoint_data,
    load_checkpoint,
    remove_run_files,
    save_checkpoint,
    software_versions,
    warn_other_software,
)
from handio.learning.pool import SerialExecutor, make_executor  # noqa: F401 - handio.learning's public names
from handio.recording.trials import frame_samples, load_task
from handio.registry import open_hand
from handio.spec import HandSpec
from handio.types import HandState, WorldSample


def load_glove_map(name_or_path: str | Path = "glove_to_shadow") -> GloveToRobotMap:
    """Load a glove-to-robot map (``configs/glove_to_hand/<name>.yaml`` or a file path).

    The rules file is the one source of truth that teleoperation's 22 x 20 matrix is generated
    from (:func:`backends.cyberglove.handmap.load_hand_map`); a Shadow-format matrix (``.txt``)
    that a lab drives teleoperation with is read back into rules
    (:meth:`~backends.cyberglove.handmap.GloveToHandMap.to_rules`), so both read one map.

    Raises:
        ConfigError: missing file or a bad field (named in the message).
    """
    text = str(name_or_path)
    if text.endswith(".txt"):
        from backends.cyberglove.handmap import GloveToHandMap

        return GloveToHandMap.load(text).to_rules()
    path = config_path(text) if text.endswith((".yaml", ".yml")) else config_path("glove_to_hand", f"{text}.yaml")
    try:
        return GloveToRobotMap.from_dict(load_yaml(path))
    except ValueError as exc:
        raise ConfigError(f"{path}: {exc}") from exc


def robot_joints(spec: HandSpec, start: np.ndarray) -> RobotJoints:
    """The actuators' limits and start pose as :mod:`gist.params` wants them (no prefix), rad."""
    names = [a.name for a in spec.actuators]
    return RobotJoints(
        lower=dict(zip(names, spec.actuator_lower.tolist())),
        upper=dict(zip(names, spec.actuator_upper.tolist())),
        start=dict(zip(names, np.asarray(start, dtype=float).tolist())),
    )


@runtime_checkable
class Resettable(Protocol):
    """A hand that can put itself and the object back at the start (a simulator)."""

    def reset(self, seed: int | None = None) -> HandState: ...  # noqa: D102


# ---------------------------------------------------------------------------------------------
# Trial signals and the trial itself


@dataclass(frozen=True)
class TrialSettings:
    """How a parameter vector becomes a trial.

    Attributes:
        hand_url: where the hand is (``mujoco://cylinder``; a hardware URL on a real hand).
        frames: ``N_frame`` of the trial.
        rate_hz: frames per second (the thesis: 20).
        adaptive: adaptive grasping control (§6.2) during the trial.
        seed: the simulator's reset seed (the same for every trial: a run is deterministic).
        hold_radius: for the single-checkpoint evaluation, the object counts as held while within
            this distance of its start, m.
    """

    hand_url: str
    frames: int = 60
    rate_hz: float = 20.0
    adaptive: bool = False
    seed: int = 0
    hold_radius: float = 0.05


def wanted_contact(script: StateActionGist, finger: str, t: float) -> bool | None:
    """The contact a finger's motion starting at normalised time ``t`` wants (for §6.2).

    Read from the stage that holds ``t``: a ``contact`` criterion on the finger wants its
    ``touching``; a ``contact_force`` one with a lower bound above 0 wants touching; otherwise
    (no criterion, or a contact change, whose direction adaptive grasping cannot follow) the
    motion does not care.
    """
    k = int(min(np.searchsorted(script.ends, t, side="right"), len(script.stages) - 1))
    for c in script.stages[k].criteria:
        if getattr(c, "finger", None) != finger:
            continue
        if c.kind == "contact":
            return bool(c.touching)
        if c.kind == "contact_force" and c.lower > 0:
            return True
    return None


def plan_from_params(
    space: ParameterSpace, x: np.ndarray, settings: TrialSettings, scene: str | None, script: StateActionGist
) -> TrialPlan:
    """The parameter file of a vector: what the trial streams and ``handio sim --play`` replays.

    Each motion carries the contact its stage wants (:func:`wanted_contact`), which adaptive
    grasping follows when ``settings.adaptive`` is on.
    """
    motions = tuple(
        MotionCommand(
            finger=m.finger,
            start=m.start,
            delta=m.delta,  # type: ignore[arg-type]
            contact=wanted_contact(script, m.finger, m.start),
        )
        for m in space.decode(x)
    )
    return TrialPlan(
        scene=scene, frames=settings.frames, rate_hz=settings.rate_hz, adaptive=settings.adaptive, motions=motions
    )


_HANDS: dict[str, HandInterface] = {}


def _hand(url: str) -> HandInterface:
    """This process's hand for ``url`` (opened on first use, then reused across trials)."""
    if url not in _HANDS:
        _HANDS[url] = open_hand(url)
    return _HANDS[url]


@dataclass(frozen=True)
class TrialEvaluator:
    """3* of Alg. 5 and 7: run one trial of a parameter vector and score it (picklable).

    Attributes:
        space: the parameter vector's meaning.
        script: the task's state-action gist, its stage ends on the trial's [0, 1].
        settings: trial settings.
        scene: scene name written into parameter files.
        stop_at_failure: stop the trial at the first failed stage (the thesis does).
    """

    space: ParameterSpace
    script: StateActionGist
    settings: TrialSettings
    scene: str | None = None
    stop_at_failure: bool = True

    def __call__(self, x: np.ndarray) -> Score:
        """``S_t`` of one trial (Eq. 6.3-6.4)."""
        return self.run(x)[0]

    def run(self, x: np.ndarray) -> tuple[Score, TrialRecord]:
        """Run a trial; return its score and its record."""
        hand = _hand(self.settings.hand_url)
        if isinstance(hand, Resettable):
            hand.reset(self.settings.seed)
        plan = plan_from_params(self.space, x, self.settings, self.scene, self.script)
        checker = StageChecker(self.script, stop_at_failure=self.stop_at_failure)
        observer = hand if isinstance(hand, WorldObserver) else None
        n = plan.frames
        ends = self.script.ends
        states: list[HandState] = []
        world: list[WorldSample] = []
        checked = 0

        def on_frame(j: int, state: HandState, sample: WorldSample | None) -> bool:
            nonlocal checked
            states.append(state)
            if sample is not None:
                world.append(sample)
            # build the samples only at checking moments: per frame would cost O(N^2)
            if checked < len(ends) and (j + 1) / n >= ends[checked] - 1e-9:
                checked += len(checker.update(frame_samples(states, world, n)))
            return not (checker.done and checker.failed)

        record = stream_trial(hand, plan, observer=observer, on_frame=on_frame)
        if not checker.done:
            checker.update(frame_samples(states, world, n))
        check = checker.result()
        score = staged_score(
            [r.passed for r in check.stages],
            [r.fraction for r in check.stages],
            self.space.stage_dims().tolist(),
            frames=record.n_frames,
            closeness=[r.closeness for r in check.stages],
        )
        return score, record

    def held_score(self, x: np.ndarray) -> float:
        """The thesis's single-checkpoint evaluation: the share of the trial before the object
        left ``hold_radius`` of its start (§6.3.2, "how long the object is stably kept in hand").
        """
        hand = _hand(self.settings.hand_url)
        if isinstance(hand, Resettable):
            hand.reset(self.settings.seed)
        plan = plan_from_params(self.space, x, self.settings, self.scene, self.script)
        record = stream_trial(hand, plan, observer=hand if isinstance(hand, WorldObserver) else None)
        pos = np.array([w.object_position for w in record.world])
        held = np.linalg.norm(pos - pos[0], axis=1) <= self.settings.hold_radius
        return single_checkpoint_score(held)


# ---------------------------------------------------------------------------------------------
# Setting a task up


@dataclass(frozen=True)
class LearningTask:
    """A learnable task: a scene, its state-action gist script, the fingers that take part.

    Attributes:
        name: task name (``cylinder_rotation``).
        scene: MuJoCo scene (``cylinder``).
        script: state-action gist file under ``configs/tasks`` (or a path).
        fingers: fingers whose meta motions become parameters.
        demo: the synthetic demonstration scenario used when no recording or gist is given.
        frames: ``N_frame`` of a trial.
    """

    name: str
    scene: str
    script: str
    fingers: tuple[str, ...]
    demo: str
    frames: int = 60


TASKS: dict[str, LearningTask] = {
    "cylinder_rotation": LearningTask(
        "cylinder_rotation", "cylinder", "cylinder_rotation.yaml", ("TH", "FF", "MF", "RF"), "screw_cap"
    ),
    "thin_cylinder_rotation": LearningTask(
        "thin_cylinder_rotation", "thin_cylinder", "thin_cylinder_rotation.yaml", ("TH", "FF", "MF", "RF"), "screw_cap"
    ),
    "star_prism_gaiting": LearningTask(
        "star_prism_gaiting",
        "star_prism",
        "star_prism_gaiting.yaml",
        ("TH", "FF", "MF", "RF", "LF"),
        "star_prism",
        frames=120,
    ),
}
"""The tasks of thesis §6.4: cylinder rotation from the screw-cap gist (Tab. 6.1), the thinner
cylinder with the same gist (Fig. 6.14), star prism gaiting with all fingers (Fig. 6.21)."""


def trial_script(script: StateActionGist, action: ActionGist) -> tuple[StateActionGist, tuple[int, int]]:
    """Put a script on an action gist's timeline and onto the trial's [0, 1].

    The trial covers the demonstration up to the last checking moment (later motions could
    never be checked, so they are not learned): stage ends are anchored on ``action``
    (:meth:`StateActionGist.resolve`) and divided by the last one.

    Args:
        script: the task's state-action gist.
        action: the chosen action gist.

    Returns:
        The rescaled script and the demonstration's frame window ``(0, f1)``.

    Raises:
        ValueError: an anchor names a motion the gist lacks, or the ends are not increasing.
    """
    resolved = script.resolve(action)
    last = float(resolved.ends[-1])
    data = resolved.to_dict()
    for stage in data["stages"]:
        stage["end"] = min(1.0, stage["end"] / last)
        stage["anchor"] = None
    data["stages"][-1]["end"] = 1.0
    return StateActionGist.from_dict(data), (0, max(1, round(last * action.n_frames)))


@dataclass(frozen=True)
class LearningSetup:
    """Everything a run needs besides the optimiser.

    Attributes:
        task: the task.
        space: the parameter vector (Eq. 6.2), its bounds and initial values.
        evaluator: the trial runner (3*).
    """

    task: LearningTask
    space: ParameterSpace
    evaluator: TrialEvaluator

    def problem(self, conventional: bool = False, start: TrialPlan | None = None) -> SearchProblem:
        """The optimiser's view: gist bounds and incremental (1*, 2*), or the conventional
        algorithms' two-sided bounds with every dimension active.

        ``start``: a plan learned with the same gist, for another object or scene (the
        cylinder's for the thinner cylinder); the search starts from its parameters in every
        stage instead of the demonstration's (``handio learn --start``).

        Raises:
            ConfigError: ``start`` has other motions than the gist's, or a parameter outside
                the bounds.
        """
        s = self.space
        lo, up = s.bounds("conventional" if conventional else "gist")
        x0 = np.clip(s.x0, lo, up)
        if start is not None:
            try:
                x0 = s.encode(start.motions)
            except ValueError as exc:
                raise ConfigError(f"start plan: {exc} (a plan of another gist?)") from exc
            outside = np.flatnonzero((x0 < lo) | (x0 > up))
            if len(outside):
                d = int(outside[0])
                raise ConfigError(
                    f"start plan: {s.names[d]} = {x0[d]:.4g} is outside its bounds "
                    f"[{lo[d]:.4g}, {up[d]:.4g}] ({len(outside)} parameters outside)"
                )
        return SearchProblem(
            lo,
            up,
            s.searchable,
            s.stage,
            s.is_time,
            x0,
            incremental=not conventional,
            max_score=s.dim + 1.0,
            learned_start=start is not None,
        )


def setup_task(
    task: LearningTask | str,
    action: ActionGist,
    *,
    script: StateActionGist | None = None,
    glove_map: GloveToRobotMap | None = None,
    frames: int | None = None,
    adaptive: bool = True,
    seed: int = 0,
) -> LearningSetup:
    """Build the parameter space and trial runner of a task from an action gist.

    Args:
        task: a :data:`TASKS` name or a task.
        action: the chosen (most popular) action gist.
        script: the state-action gist (default: the task's file).
        glove_map: glove-to-robot map (default ``configs/glove_to_hand/glove_to_shadow.yaml``).
        frames: trial frames (default: the task's).
        adaptive: adaptive grasping control (§6.2; on, as the thesis does "for a first
            attempt of the tasks").
        seed: the simulator's reset seed.

    Raises:
        ConfigError: unknown task, or a script/map that does not fit the gist.
    """
    if isinstance(task, str):
        if task not in TASKS:
            raise ConfigError(f"task: unknown {task!r}; known: {sorted(TASKS)}")
        task = TASKS[task]
    settings = TrialSettings(f"mujoco://{task.scene}", frames or task.frames, adaptive=adaptive, seed=seed)
    hand = _hand(settings.hand_url)
    start = hand.reset(seed).targets if isinstance(hand, Resettable) else hand.read().targets
    if start is None:
        start = hand.spec.actuator_positions(hand.read().positions)
    try:
        trial, window = trial_script(script or load_task(task.script), action)
        motions = select_motions(action, task.fingers, window)
        space = build_parameter_space(
            motions,
            glove_map or load_glove_map(),
            robot_joints(hand.spec, start),
            window,
            trial.ends[:-1].tolist() + [1.0],
        )
    except ValueError as exc:
        raise ConfigError(f"task {task.name}: {exc}") from exc
    return LearningSetup(task, space, TrialEvaluator(space, trial, settings, task.scene))


# ---------------------------------------------------------------------------------------------
# The learning loop


def progress_line(entry: dict[str, Any]) -> str:
    """One line of the progress display."""
    return (
        f"[{entry['algo']}] iter {entry['iteration']:3d}  trials {entry['trials']:5d}  "
        f"best S_t {entry['best_total']:7.2f}/{entry['max_score']:.0f} (S_a {entry['best_achievement']:.2f}, "
        f"stages {entry['best_passed']}/{entry['n_stages']})  active {entry['active_dims']:3d}  "
        f"{entry['trials_per_s']:6.1f} trials/s"
    )


def _chunks(n: int, workers: int) -> int:
    return max(1, math.ceil(n / (4 * workers)))


def _trial_identity(setup: LearningSetup) -> dict[str, Any]:
    """What makes a run's trials the same trials: the task and how a vector becomes a trial."""
    return {"task": setup.task.name, **asdict(setup.evaluator.settings)}


CHECKPOINT_S = 5.0
"""The least time between two checkpoints, s: a 20-dimension batch of fast trials takes well
under a second, and rewriting the whole state after each would cost more than the trials. A
killed run loses at most this much; its resumed run is the same (:mod:`handio.learning.checkpoint`)."""


def _resume(setup: LearningSetup, optimizer: Optimizer, out: Path) -> tuple[RunState, bytes]:
    """The state in ``out/checkpoint.json``, restored into ``optimizer``, and the log's lines
    that agree with it; nothing is written.

    Raises:
        ConfigError: a bad checkpoint, one of another run, or a log cut short.
    """
    path = out / CHECKPOINT
    saved = load_checkpoint(path)
    trial = _trial_identity(setup)
    check_same_run(saved, optimizer, trial, path)
    warn_other_software(saved, path)
    kept, entries = agreeing_log(out, saved.batches)
    try:
        optimizer.load_state(saved.optimizer)
    except ValueError as exc:
        raise ConfigError(f"{path}: not a learning checkpoint: {exc}") from None
    state = RunState(
        optimizer, trial, entries, saved.wall_s, saved.first_pass_trials, saved.first_pass_wall_s, dict(saved.versions)
    )
    return state, kept


def run_learning(
    setup: LearningSetup,
    optimizer: Optimizer,
    executor: Executor,
    out_dir: Path | str,
    *,
    budget: int = 4000,
    workers: int = 1,
    resume: bool = False,
    force: bool = False,
    stop_when_passed: bool = False,
    method: str | None = None,
    progress: TextIO | None = sys.stderr,
    checkpoint_s: float = CHECKPOINT_S,
) -> RunState:
    """Learn: ask the optimiser, run the trials on the executor, tell the scores, log, checkpoint.

    Every check is made before anything in ``out_dir`` is written
    (:func:`~handio.learning.checkpoint.check_run_folder`): a folder that holds a run is started
    over only with ``force``, and ``resume`` needs its checkpoint.

    Args:
        setup: task, parameter space and trial runner.
        optimizer: a fresh optimiser; resuming restores the checkpoint's state into it.
        executor: where trials run (process pool, Dask ``client.get_executor()``, serial).
        out_dir: the run's folder.
        budget: most trials (at least 1); a batch that would exceed it is not started.
        workers: trial workers (for ``map``'s chunk size and the log).
        resume: continue from ``out_dir/checkpoint.json``; its method and settings must be
            ``optimizer``'s, its trials ``setup``'s. A run started under other software versions
            goes on with a ``RuntimeWarning`` that names them.
        force: start over in a folder that holds a run (its files are removed first).
        stop_when_passed: end as soon as a trial passes every stage (for timing "trials to pass").
        method: the method's name for the best plan's header (``handio learn --algo``, e.g.
            ``cma-close``; default: the optimiser's, ``cma``).
        progress: where the progress lines go (None: silent).
        checkpoint_s: the least time between checkpoints, s (0: after every batch); the last
            batch is always checkpointed.

    Returns:
        The final run state.

    Raises:
        ConfigError: ``budget`` below 1; a folder that holds a run, neither resumed nor forced;
            resuming without a checkpoint, from a bad one, or from one of another method, other
            settings or other trials (the message names each that differs).
    """
    out = Path(out_dir)
    if budget < 1:
        raise ConfigError(f"budget: {budget!r} must be at least 1 trial")
    check_run_folder(out, resume=resume, force=force)
    if resume:
        state, kept = _resume(setup, optimizer, out)
        check_output(out, "--out", folder=True)
        if not (out / LOG).exists() or (out / LOG).stat().st_size != len(kept):  # logged after the checkpoint
            atomic_write(out / LOG, kept)
    else:
        check_output(out, "--out", folder=True)
        if force:
            remove_run_files(out)
        state = RunState(optimizer, _trial_identity(setup))
        atomic_write(out / LOG, b"")
        save_checkpoint(out, checkpoint_data(state))  # a run killed before its first timed one resumes too
    opt = state.optimizer
    problem = opt.problem
    # The state after the last tell: a batch cancelled for the budget has already moved the
    # search (PSO's particles, the random generator), so the checkpoint must come from before it.
    snapshot, saved_at, unsaved = checkpoint_data(state), time.monotonic(), False
    with (out / LOG).open("a", encoding="utf-8") as log:
        while not opt.done and opt.trials < budget:
            if stop_when_passed and state.first_pass_trials is not None:
                break
            began = time.perf_counter()
            try:
                xs = opt.ask()
            except RuntimeError:  # the method's own end, e.g. LSRS bounds collapsed
                break
            if opt.trials + len(xs) > budget and opt.trials > 0:
                opt.cancel()
                break
            scores = list(executor.map(setup.evaluator, list(xs), chunksize=_chunks(len(xs), workers)))
            opt.tell(xs, scores)
            took = time.perf_counter() - began
            state.wall_s += took
            best = opt.best_score
            assert best is not None
            if state.first_pass_trials is None and best.all_passed:
                state.first_pass_trials, state.first_pass_wall_s = opt.trials, state.wall_s
            entry = {
                "algo": opt.name,
                "batch": len(state.log) + 1,
                "iteration": opt.iteration,
                "trials": opt.trials,
                "batch_size": len(xs),
                "wall_s": round(state.wall_s, 3),
                "trials_per_s": len(xs) / took if took > 0 else float("inf"),
                "best_total": best.total,
                "best_achievement": best.achievement,
                "best_passed": best.passed,
                "n_stages": best.n_stages,
                "max_score": problem.max_score,
                "mean_total": float(np.mean([s.total for s in scores])),
                "mean_achievement": float(np.mean([s.achievement for s in scores])),
                "active_dims": int(problem.active(best).sum()),
                "workers": workers,
            }
            state.log.append(entry)
            # The log first, then the checkpoint: a kill between them leaves the log ahead, which
            # a resume cuts back to the checkpoint (agreeing_log).
            log.write(json.dumps(entry) + "\n")
            log.flush()
            snapshot, unsaved = checkpoint_data(state), True
            if time.monotonic() - saved_at >= checkpoint_s:
                save_checkpoint(out, snapshot)
                saved_at, unsaved = time.monotonic(), False
            if progress is not None:
                print(progress_line(entry), file=progress, flush=True)
    if unsaved:
        save_checkpoint(out, snapshot)
    write_result(setup, state, out, method)
    return state


def write_result(setup: LearningSetup, state: RunState, out: Path, method: str | None = None) -> None:
    """Write ``best_plan.yaml`` (for ``handio sim --play``; its header names ``method``, by
    default the optimiser) and ``best.json``, each atomically; nothing before a trial has run.
    """
    opt = state.optimizer
    if opt.best_score is None:
        return
    ev = setup.evaluator
    plan = plan_from_params(setup.space, opt.best_x, ev.settings, ev.scene, ev.script)
    header = (
        f"# Learned by handio learn {setup.task.name} ({method or opt.name}): S_t "
        f"{opt.best_score.total:.3f} of {setup.space.dim + 1}\n"
    )
    atomic_write(out / "best_plan.yaml", header + yaml.safe_dump(plan.model_dump(mode="json"), sort_keys=False))
    result = {
        "task": setup.task.name,
        "algo": opt.describe(),
        "trials": opt.trials,
        "wall_s": state.wall_s,
        "d_m": setup.space.dim,
        "max_score": setup.space.dim + 1,
        "best_score": asdict(opt.best_score),
        "first_pass_trials": state.first_pass_trials,
        "first_pass_wall_s": state.first_pass_wall_s,
        "names": list(setup.space.names),
        "best_x": opt.best_x.tolist(),
        "x0": setup.space.x0.tolist(),
        "versions": software_versions(),
    }
    atomic_write(out / "best.json", json.dumps(result, indent=1))


def read_log(out_dir: Path | str) -> list[dict[str, Any]]:
    """The per-batch log of a run folder."""
    lines = Path(out_dir, "log.jsonl").read_text(encoding="utf-8").splitlines()
    return [json.loads(line) for line in lines if line.strip()]


def iteration_curves(log: Sequence[dict[str, Any]]) -> Iterator[tuple[int, float, float, float, float]]:
    """Per algorithm iteration: (iteration, best S_t so far, mean S_t, best S_a, mean S_a).

    Batches of one iteration (LSRS runs many) are pooled, weighted by their size.
    """
    by_iter: dict[int, list[dict[str, Any]]] = {}
    for e in log:
        by_iter.setdefault(int(e["iteration"]), []).append(e)
    for it in sorted(by_iter):
        es = by_iter[it]
        n = sum(e["batch_size"] for e in es)
        yield (
            it,
            es[-1]["best_total"],
            sum(e["mean_total"] * e["batch_size"] for e in es) / n,
            es[-1]["best_achievement"],
            sum(e["mean_achievement"] * e["batch_size"] for e in es) / n,
        )


def stalls(log: Sequence[dict[str, Any]]) -> dict[str, int]:
    """Where a run's best ``S_t`` stopped rising, up to its first trial that passes every stage.

    Whether restarting a stuck search can pay depends on these: a restart only helps if the
    fresh search passes in the trials left after the stall is recognised, and recognising it
    must wait longer than the stalls that runs which do pass sit through.

    Returns:
        ``last_gain_trials``: trials when the best last rose (the pass, for a run that passes);
        ``longest_stall_trials``: the most trials between two rises before that;
        ``stall_at_end_trials``: trials after the last rise (0 for a run that passes).
    """
    best, last_gain, longest, end = -math.inf, 0, 0, 0
    for e in log:
        end = e["trials"]
        if e["best_total"] > best:
            if best > -math.inf:
                longest = max(longest, end - last_gain)
            best, last_gain = e["best_total"], end
        if e["best_passed"] == e["n_stages"]:
            break
    return {"last_gain_trials": last_gain, "longest_stall_trials": longest, "stall_at_end_trials": end - last_gain}


def plot_learning_curves(runs: dict[str, Sequence[dict[str, Any]]], path: Path | str, title: str = "") -> Path:
    """Fig. 6.10: overall score ``S_t`` and achievement ``S_a`` per iteration, per algorithm,
    and a third panel, best ``S_t`` against trials: an iteration is 200 trials for the thesis's
    PSO and about 14 for CMA-ES, so only trials put the methods on one axis.

    Args:
        runs: label -> the run's log (:func:`read_log`).
        path: PNG to write.
        title: figure title.

    Raises:
        MissingDependency: matplotlib is not installed.
    """
    from gist.optional import require_matplotlib

    plt = require_matplotlib()
    fig, (ax_t, ax_a, ax_n) = plt.subplots(1, 3, figsize=(16, 4))
    for label, log in runs.items():
        rows = np.array(list(iteration_curves(log)))
        if rows.size == 0:
            continue
        (line,) = ax_t.plot(rows[:, 0], rows[:, 1], marker="o", ms=3, label=f"{label} best")
        ax_t.plot(rows[:, 0], rows[:, 2], ls="--", color=line.get_color(), label=f"{label} mean")
        ax_a.plot(rows[:, 0], rows[:, 3], marker="o", ms=3, color=line.get_color(), label=f"{label} best")
        ax_a.plot(rows[:, 0], rows[:, 4], ls="--", color=line.get_color(), label=f"{label} mean")
        trials = [e["trials"] for e in log]
        ax_n.step(trials, [e["best_total"] for e in log], where="post", color=line.get_color(), label=label)
    ax_t.set(xlabel="iteration", ylabel="overall score S_t (Eq. 6.4)", title="(a) S_t")
    ax_a.set(xlabel="iteration", ylabel="achievement score S_a (Eq. 6.3)", title="(b) S_a", ylim=(0, 1.05))
    ax_n.set(xlabel="trials", ylabel="best S_t so far", title="(c) best S_t by trials")
    for ax in (ax_t, ax_a, ax_n):
        ax.legend(fontsize=7)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    png = io.BytesIO()
    fig.savefig(png, format="png", dpi=110)
    plt.close(fig)
    atomic_write(path, png.getvalue())
    return path
