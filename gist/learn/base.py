"""The small optimiser interface every babbling learner implements.

The thesis (§6.3.2): "no matter what a new algorithm becomes available, we only need to
integrate it with the parameter initialization 1*, the dimension of parameter updating 2*, and
the executing function 3*". Here those three are the :class:`SearchProblem`: its bounds (1*),
its :meth:`SearchProblem.active` dimensions for a score (2*), and the scores the caller feeds
back after running the trials (3*). A method subclasses :class:`Optimizer` and writes
:meth:`Optimizer._ask` and :meth:`Optimizer._tell`; the base keeps the best solution, the
trial count and the random generator (one seeded ``numpy.random.Generator``, so a run is
reproducible). :meth:`Optimizer.state_dict` gives a method's whole state as plain data (lists,
numbers, strings: JSON-ready, never a pickle) and :meth:`Optimizer.load_state` puts it back, the
generator's state included, so a resumed search asks exactly what the uninterrupted one would.

Scores are maximised (``S_t``); see guide §4.6 for why the thesis's "f(x) < f(p)" reads so.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from gist.learn.evaluation import Score, active_mask, better


@dataclass(frozen=True)
class SearchProblem:
    """What an optimiser needs to know about the parameters (1* and 2*).

    Attributes:
        lower, upper: bounds per dimension (gist or conventional; equal for dummies).
        searchable: per dimension, False for dummies and fixed joints (never changed).
        stage: per dimension, the stage that first proves it (0-based).
        is_time: per dimension, True for a normalised start time (steps differ from angles').
        x0: the initial values: the demonstration's, or a learned plan's (``learned_start``).
        incremental: 2* on: only the dimensions of the passed stages plus the current one move.
        max_score: the best possible ``S_t`` (``d_m + 1``); reaching it ends the search.
        learned_start: ``x0`` is a learned plan's (``handio learn --start``), a robot's motions
            in every stage, so a local search starts there in every stage (:attr:`grown_start`).
    """

    lower: np.ndarray
    upper: np.ndarray
    searchable: np.ndarray
    stage: np.ndarray
    is_time: np.ndarray
    x0: np.ndarray
    incremental: bool = True
    max_score: float = float("inf")
    learned_start: bool = False

    def __post_init__(self) -> None:
        n = len(self.lower)
        for name in ("upper", "searchable", "stage", "is_time", "x0"):
            if len(getattr(self, name)) != n:
                raise ValueError(f"SearchProblem.{name}: {len(getattr(self, name))} entries, lower has {n}")
        if np.any(self.upper < self.lower):
            d = int(np.flatnonzero(self.upper < self.lower)[0])
            raise ValueError(f"SearchProblem.upper[{d}] = {self.upper[d]!r} is below lower {self.lower[d]!r}")

    @property
    def dim(self) -> int:
        """Number of dimensions (``d_m``)."""
        return len(self.lower)

    def active(self, score: Score | None) -> np.ndarray:
        """Dimensions that may change around a solution with this score (2*).

        A solution not yet scored (None) activates the first stage only.
        """
        passed = 0 if score is None else score.passed
        return active_mask(self.stage, self.searchable, passed, self.incremental)

    def clip(self, x: np.ndarray) -> np.ndarray:
        """``x`` clipped into the bounds (rows or a single vector)."""
        return np.clip(x, self.lower, self.upper)

    @property
    def still(self) -> np.ndarray:
        """The null motion: no joint change (0, clipped into the bounds).

        Start times and unsearchable dimensions keep ``x0``.
        """
        angle = self.searchable & ~self.is_time
        return np.where(angle, np.clip(0.0, self.lower, self.upper), self.x0)

    @property
    def grown_start(self) -> np.ndarray:
        """Where a local search starts: the demonstration's values for the first stage, the
        null motion (:attr:`still`) for the later ones; a learned plan's (``learned_start``)
        for every stage.

        The stage before a later one ends in a grasp it has just proved; the demonstration's
        changes for the later stages are a human's, many times what a robot's object may take
        (see :mod:`gist.learn.cmaes`), while small changes keep the object and can grow. A
        plan learned for another object of the same gist already holds a robot's changes.
        """
        if self.learned_start:
            return self.x0
        return np.where(self.stage > 0, self.still, self.x0)

    def uniform(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` vectors drawn uniformly in the bounds; unsearchable dimensions keep ``x0``."""
        x = rng.uniform(self.lower, self.upper, size=(n, self.dim))
        x[:, ~self.searchable] = self.x0[~self.searchable]
        return x


class Optimizer(ABC):
    """Ask-tell babbling learner over a :class:`SearchProblem`.

    Args:
        problem: bounds, active dimensions, initial values.
        rng: the run's random generator (seeded by the caller).

    Subclasses set ``name`` and ``settings`` (their keyword settings by name, for logs and for
    checking that a resumed run is the one asked for) and write ``_ask`` (candidates to try
    next, shape (n, d)) and ``_tell`` (their scores, in the same order). ``iteration`` is the
    algorithm's own loop count (PSO: swarm updates; LSRS: line-search/re-start loops), used by
    learning curves. A method that sets ``tie_break`` ranks trials of the same ``S_t`` by their
    closeness (:func:`~gist.learn.evaluation.better`), the best solution kept here included.
    """

    name: str = ""
    settings: dict[str, Any]
    tie_break: bool = False

    def __init__(self, problem: SearchProblem, rng: np.random.Generator) -> None:
        self.problem = problem
        self.rng = rng
        self.iteration = 0
        self.trials = 0
        self.best_x: np.ndarray = problem.x0.copy()
        self.best_score: Score | None = None
        self._pending: np.ndarray | None = None
        self._cancelled = False

    @property
    def done(self) -> bool:
        """The search is over (iterations spent, the maximum score reached, or stuck)."""
        if self._cancelled:
            return True
        if self.best_score is not None and self.best_score.total >= self.problem.max_score - 1e-9:
            return True
        return self._exhausted()

    def ask(self) -> np.ndarray:
        """The next candidates to try, shape (n, d), inside the bounds.

        Raises:
            RuntimeError: the previous batch was not told yet, or the search is done.
        """
        if self._pending is not None:
            raise RuntimeError(f"{self.name}: ask() called twice without tell()")
        if self.done:
            raise RuntimeError(f"{self.name}: ask() after the search ended")
        xs = np.atleast_2d(self._ask())
        self._pending = xs.copy()
        return xs

    def tell(self, xs: np.ndarray, scores: Sequence[Score]) -> None:
        """Report the scores of the candidates of the last :meth:`ask`, in order.

        Raises:
            ValueError: not the asked candidates, or not one score each.
        """
        if self._pending is None or np.shape(xs) != self._pending.shape or not np.array_equal(xs, self._pending):
            raise ValueError(f"{self.name}: tell() needs exactly the candidates of the last ask()")
        if len(scores) != len(xs):
            raise ValueError(f"{self.name}: {len(scores)} scores for {len(xs)} candidates")
        self._pending = None
        self.trials += len(xs)
        for x, s in zip(xs, scores):
            if better(s, self.best_score, self.tie_break):
                self.best_x, self.best_score = np.array(x, dtype=float), s
        self._tell(np.asarray(xs, dtype=float), list(scores))

    def cancel(self) -> None:
        """Forget the candidates of the last :meth:`ask` (a batch that will not be run); the
        search cannot continue afterwards.
        """
        self._pending = None
        self._cancelled = True

    @abstractmethod
    def _ask(self) -> np.ndarray: ...

    @abstractmethod
    def _tell(self, xs: np.ndarray, scores: list[Score]) -> None: ...

    @abstractmethod
    def _exhausted(self) -> bool:
        """The method's own stopping rule (iterations spent, bounds collapsed)."""

    def describe(self) -> dict[str, Any]:
        """Settings for logs (JSON-ready): the method, its mode, its ``settings``, then :meth:`_progress`."""
        return {"name": self.name, "incremental": self.problem.incremental, **self.settings, **self._progress()}

    def _progress(self) -> dict[str, Any]:
        """What a method adds to :meth:`describe` about how its search went (none by default)."""
        return {}

    # -- state as plain data -----------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        """The search's whole state as plain data (JSON-ready), between a tell and the next ask.

        The problem and the settings are not in it: :meth:`load_state` restores into an
        optimiser built with them.

        Raises:
            RuntimeError: called between :meth:`ask` and :meth:`tell`.
        """
        if self._pending is not None:
            raise RuntimeError(f"{self.name}: state_dict() between ask() and tell()")
        return {
            "method": self.name,
            "iteration": int(self.iteration),
            "trials": int(self.trials),
            "best_x": floats(self.best_x),
            "best_score": score_data(self.best_score),
            "cancelled": bool(self._cancelled),
            "rng": self.rng.bit_generator.state,
            **self._state(),
        }

    def load_state(self, data: Mapping[str, Any]) -> None:
        """Continue from a :meth:`state_dict` of an optimiser of this method, problem and settings.

        Raises:
            ValueError: the data is not such a state (the message names the field).
        """
        try:
            if data["method"] != self.name:
                raise ValueError(f"method: {data['method']!r}, this optimiser is {self.name!r}")
            saved = data["rng"]
            kind = type(self.rng.bit_generator).__name__
            if not isinstance(saved, dict) or saved.get("bit_generator") != kind:
                raise ValueError(f"rng: not a {kind} state")
            self.rng.bit_generator.state = saved
            self.iteration = count(data, "iteration")
            self.trials = count(data, "trials")
            self.best_x = array(data, "best_x", (self.problem.dim,))
            self.best_score = score_from(data["best_score"], "best_score")
            self._cancelled = bool(data["cancelled"])
            self._pending = None
            self._load_state(data)
        except ValueError as exc:
            raise ValueError(f"{self.name} state: {exc}") from None
        except (KeyError, TypeError, IndexError, AttributeError) as exc:
            raise ValueError(f"{self.name} state: bad or missing field: {exc!r}") from None

    @abstractmethod
    def _state(self) -> dict[str, Any]:
        """The method's own state (plain data)."""

    @abstractmethod
    def _load_state(self, data: Mapping[str, Any]) -> None:
        """Restore what :meth:`_state` gave (raise ValueError, KeyError or TypeError if bad)."""


# Plain-data helpers for the methods' states: floats go through Python's float, whose repr
# (what JSON writes) reads back to the same bits, so a restored state is exact.


def floats(x: np.ndarray) -> list[Any]:
    """An array as nested lists of Python floats."""
    return np.asarray(x, dtype=float).tolist()


def array(data: Mapping[str, Any], key: str, shape: tuple[int | None, ...], dtype: type = float) -> np.ndarray:
    """``data[key]`` as an array of ``shape`` (None: any length there), finite.

    Raises:
        ValueError: another shape, or a value that is not a finite number.
    """
    try:
        a: np.ndarray = np.array(data[key], dtype=dtype)
    except (TypeError, ValueError):
        raise ValueError(f"{key}: not an array of numbers") from None
    if a.ndim != len(shape) or any(n is not None and n != m for n, m in zip(shape, a.shape)):
        want = "x".join("n" if n is None else str(n) for n in shape)
        raise ValueError(f"{key}: shape {'x'.join(map(str, a.shape)) or 'scalar'}, expected {want}")
    if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
        raise ValueError(f"{key}: a value that is not finite")
    return a


def count(data: Mapping[str, Any], key: str) -> int:
    """``data[key]`` as a non-negative integer."""
    value = data[key]
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise ValueError(f"{key}: {value!r} is not a count")
    return value


def score_data(score: Score | None) -> dict[str, Any] | None:
    """A score as plain data (None stays None)."""
    if score is None:
        return None
    d = asdict(score)
    return {k: (int(v) if isinstance(v, (int, np.integer)) else float(v)) for k, v in d.items()}


def score_from(data: Any, what: str) -> Score | None:
    """Inverse of :func:`score_data`.

    Raises:
        ValueError: not a score's fields, or a value that is not a finite number.
    """
    if data is None:
        return None
    if not isinstance(data, dict):
        raise ValueError(f"{what}: not a score")
    try:
        score = Score(**data)
    except TypeError:
        raise ValueError(f"{what}: not a score's fields ({sorted(data)})") from None
    for name, value in asdict(score).items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
            raise ValueError(f"{what}.{name}: {value!r} is not a finite number")
    return score


def scores_from(data: Any, what: str) -> list[Score | None]:
    """A list of :func:`score_data` values back as scores."""
    if not isinstance(data, list):
        raise ValueError(f"{what}: not a list")
    return [score_from(s, f"{what}[{i}]") for i, s in enumerate(data)]


def check_settings(owner: str, settings: Mapping[str, Any], **rules: tuple[bool, str]) -> None:
    """Raise ValueError naming the first setting that breaks its rule.

    Args:
        owner: the method's class name, for the message (``PSO.n_iter: 0 must be at least 1``).
        settings: the method's settings by name.
        rules: per setting, whether it holds and what it must be.
    """
    for field, (ok, rule) in rules.items():
        if not ok:
            raise ValueError(f"{owner}.{field}: {settings[field]!r} must be {rule}")


OPTIMIZERS: dict[str, Callable[..., Optimizer]] = {}
"""Method name -> class. Each method module registers its classes when it is imported, and
``gist/learn/__init__.py`` imports every method module, which Python runs before any of its
submodules (this one included): the registry is full whatever ``gist.learn`` name is imported
first. This module imports no method, so there is no import cycle."""


def make_optimizer(name: str, problem: SearchProblem, rng: np.random.Generator, **settings: Any) -> Optimizer:
    """Build a registered optimiser by name with its settings.

    Raises:
        ValueError: unknown method (the message lists the known ones).
    """
    if name not in OPTIMIZERS:
        raise ValueError(f"algo: unknown {name!r}; known: {sorted(OPTIMIZERS)}")
    return OPTIMIZERS[name](problem, rng, **settings)
