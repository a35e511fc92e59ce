"""Setting a learning task up: the task catalogue, the demonstration's gist, the parameter space.

A task (``configs/learning/tasks.yaml``) names a scene, a state-action gist script, the fingers
that take part and a synthetic demonstration scenario. :func:`setup_task` puts the script on the
chosen action gist's timeline (:func:`trial_script`), builds the parameter vector of Eq. 6.2 with
its bounds (1*) from the gist's meta motions (:func:`gist.params.build_parameter_space`) and the
trial evaluator (3*) on the task's hand.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from gist.action import ActionGist, GistParams, extract_action_gist
from gist.learn import SearchProblem
from gist.params import GloveToRobotMap, ParameterSpace, RobotJoints, build_parameter_space, select_motions
from gist.popularity import rank_gists
from gist.state import StateActionGist
from gist.synth import generate
from gist.units import frame_rate
from handio.config import config_path, load_model, load_yaml, resolve_config
from handio.controller import TrialPlan
from handio.errors import ConfigError
from handio.gloves import load_glove_layout
from handio.learning.evaluator import HandCache, Resettable, TrialEvaluator, TrialSettings, process_hands
from handio.recording.glove_files import load_glove_recording
from handio.recording.trials import load_task
from handio.spec import HandSpec


class LearningTask(BaseModel):
    """A learnable task: a scene, its state-action gist script, the fingers that take part.

    Attributes:
        name: task name (``cylinder_rotation``).
        scene: MuJoCo scene (``cylinder``); the default hand is ``mujoco://SCENE``.
        script: state-action gist file under ``configs/tasks`` (or a path).
        fingers: fingers whose meta motions become parameters.
        demo: the synthetic demonstration scenario used when no recording or gist is given.
        frames: ``N_frame`` of a trial.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str = Field(default="", description="the catalogue's key (filled in when the catalogue loads)")
    scene: str = Field(min_length=1)
    script: str = Field(min_length=1)
    fingers: tuple[str, ...] = Field(min_length=1)
    demo: str = Field(min_length=1)
    frames: int = Field(default=60, ge=1)


class TaskCatalogue(BaseModel):
    """``configs/learning/tasks.yaml``: task name -> its entry (unknown keys refused)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    tasks: dict[str, LearningTask] = Field(min_length=1)

    @model_validator(mode="after")
    def _names_are_keys(self) -> TaskCatalogue:
        for key, task in self.tasks.items():
            if task.name not in ("", key):
                raise ValueError(f"tasks.{key}.name: {task.name!r} differs from its key {key!r}")
        return self


def load_tasks(path: Path | str | None = None) -> dict[str, LearningTask]:
    """The task catalogue (default ``configs/learning/tasks.yaml``).

    Raises:
        ConfigError: a missing file, or a bad or unknown field (named in the message).
    """
    catalogue: TaskCatalogue = load_model(TaskCatalogue, path or config_path("learning", "tasks.yaml"))
    return {key: task.model_copy(update={"name": key}) for key, task in catalogue.tasks.items()}


TASKS: dict[str, LearningTask] = load_tasks()
"""The tasks of thesis §6.4 (``configs/learning/tasks.yaml``)."""


def task_named(name: str) -> LearningTask:
    """A task of :data:`TASKS` by name.

    Raises:
        ConfigError: an unknown name (the known ones are listed).
    """
    if name not in TASKS:
        raise ConfigError(f"task: unknown {name!r}; known: {sorted(TASKS)}")
    return TASKS[name]


GIST_PARAMS = GistParams.best(sigma=5.0)
"""Extraction settings for the demonstrations the learning stage reads: the best setting of
:class:`~gist.action.GistParams` (a sensor flickering between two counts is still, the
CyberGlove's between-finger abduction sensors do not keep a finger from idling) at sigma 5
frames, which gives the popular screw-cap gist the structure of Fig. 6.8 (thumb 6-7, first
6-5, middle 5-2, ring 5-idle-1 up to the last check of Tab. 6.1: ``d_m = 40``)."""


def most_popular_gist(scenario: str) -> ActionGist:
    """The most popular action gist (Eq. 5.3) of a scenario's synthetic demonstration set (its
    default seed, the one the task files' stage ends were resolved on; under 1 s).
    """
    layout = load_glove_layout("cyberglove_22")
    demos = generate(scenario)
    gists = [extract_action_gist(d.raw, d.times, layout.channel_map(), GIST_PARAMS, d.raw_bits) for d in demos]
    ranking = rank_gists([[(m.finger, m.label) for m in g.sequence(include_idle=False)] for g in gists])
    return gists[ranking[0].index]


def recordings_gist(
    paths: Sequence[Path | str], glove: str = "cyberglove_22", *, sigma_s: float | None = None
) -> ActionGist:
    """The most popular action gist (Eq. 5.3) of glove recordings (CSV) of a task.

    Args:
        paths: the recordings.
        glove: their glove layout.
        sigma_s: the GMRF's sigma (Eq. 3.2), seconds, resolved for each recording's own frame
            rate (as ``handio gist extract --sigma``); None keeps :data:`GIST_PARAMS`' 5 frames,
            the setting the tasks' stage ends were resolved on. The other settings are
            :data:`GIST_PARAMS`'.

    Raises:
        ConfigError: a recording or the layout cannot be read.
    """
    layout = load_glove_layout(glove)
    recs = [load_glove_recording(p, layout) for p in paths]
    gists = []
    for r in recs:
        params = (
            GIST_PARAMS if sigma_s is None else dataclasses.replace(GIST_PARAMS, sigma=sigma_s * frame_rate(r.times))
        )
        gists.append(extract_action_gist(r.raw, r.times, layout.channel_map(), params, layout.raw_bits))
    return gists[rank_gists([[(m.finger, m.label) for m in g.sequence(include_idle=False)] for g in gists])[0].index]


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
    path = resolve_config(text, "glove_to_hand")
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
    hand_url: str | None = None,
    hands: HandCache | None = None,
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
        hand_url: the hand the trials run on (default ``mujoco://SCENE`` of the task); the
            same code runs them on ``shadow-can://...``.
        hands: where the hand is opened and kept (default: this thread's shared cache; give
            your own to close the hand when done, as the Gymnasium environments do).

    Raises:
        ConfigError: unknown task, a bad hand URL, or a script/map that does not fit the gist.
    """
    if isinstance(task, str):
        task = task_named(task)
    hands = hands if hands is not None else process_hands()
    url = hand_url or f"mujoco://{task.scene}"
    settings = TrialSettings(url, frames or task.frames, adaptive=adaptive, seed=seed)
    hand = hands.get(url)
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
    return LearningSetup(task, space, TrialEvaluator(space, trial, settings, task.scene, hands=hands))
