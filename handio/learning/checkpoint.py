"""A learning run's folder: what may be started or resumed there, and its checkpoint.

A run folder holds ``log.jsonl`` (one JSON object per batch, appended), ``checkpoint.json`` (the
search's state as plain data, rewritten whole and atomically), ``best_plan.yaml``, ``best.json``
and ``learning_curves.png``. The checkpoint is data only: numbers, strings and lists, read by
:func:`json.loads` and checked field by field, never unpickled. An older handio's
``checkpoint.pkl`` is never read: loading a pickle can run any code its author chose.

Starting and resuming are checked before anything is written (:func:`check_run_folder`): a folder
that holds a run is not started over without ``force``, and ``resume`` needs a checkpoint.

The log and the checkpoint agree on resume: a run killed after appending a batch to the log and
before checkpointing it has one line more than its checkpoint (more, where checkpoints are
written every few seconds). Resuming keeps the log's first lines, as many as the checkpoint has
batches, and runs the rest again; the search asks the same trials, so the resumed run is the
uninterrupted one (:func:`agreeing_log`).
"""

from __future__ import annotations

import json
import platform
import warnings
from dataclasses import dataclass, field
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from gist.learn import Optimizer
from handio.config import load_json, read_bytes
from handio.errors import ConfigError
from handio.files import atomic_write_json

CHECKPOINT = "checkpoint.json"
OLD_CHECKPOINT = "checkpoint.pkl"
LOG = "log.jsonl"
RUN_FILES = (LOG, CHECKPOINT, OLD_CHECKPOINT, "best_plan.yaml", "best.json", "learning_curves.png")
"""The files a learning run writes in its folder (``--force`` removes them to start over)."""

FORMAT = "handio-learn-checkpoint"
VERSION = 2


LEARNING_PACKAGES = ("numpy", "mujoco", "cma")
"""The packages whose versions a learning run's trials depend on: the same seed and code give
another run under another MuJoCo (contact dynamics), ``cma`` (its sampling and adaptation) or
NumPy (its random streams)."""


def software_versions() -> dict[str, str]:
    """Python's and :data:`LEARNING_PACKAGES`' versions (``"absent"`` for one not installed),
    written into checkpoints, ``best.json`` and ``benchmarks/learning.py``'s JSON so a figure can
    be rerun under the software that gave it.
    """
    found = {"python": platform.python_version()}
    for name in LEARNING_PACKAGES:
        try:
            found[name] = version(name)
        except PackageNotFoundError:
            found[name] = "absent"
    return found


@dataclass
class RunState:
    """A run so far: the optimiser, the trials it searches (task and trial settings), the log,
    and the software versions the run started under (:func:`software_versions`).
    """

    optimizer: Optimizer
    trial: dict[str, Any]
    log: list[dict[str, Any]] = field(default_factory=list)
    wall_s: float = 0.0
    first_pass_trials: int | None = None
    first_pass_wall_s: float | None = None
    versions: dict[str, str] = field(default_factory=software_versions)


class Checkpoint(BaseModel):
    """``checkpoint.json``: what resumes a run (checked on load; unknown fields refused)."""

    model_config = ConfigDict(extra="forbid")

    format: Literal["handio-learn-checkpoint"]
    version: Literal[2]
    method: str
    incremental: bool
    settings: dict[str, Any]
    trial: dict[str, Any]
    lower: list[float]
    upper: list[float]
    x0: list[float]
    batches: int = Field(ge=0)
    wall_s: float = Field(ge=0, allow_inf_nan=False)
    first_pass_trials: int | None = Field(default=None, ge=0)
    first_pass_wall_s: float | None = Field(default=None, ge=0, allow_inf_nan=False)
    versions: dict[str, str]
    optimizer: dict[str, Any]

    def identity(self) -> dict[str, Any]:
        """What makes the checkpoint's run that run (see :func:`check_same_run`)."""
        return {
            "method": self.method,
            "incremental": self.incremental,
            "dimensions": len(self.lower),
            **self.settings,
            **self.trial,
        }


def _identity(opt: Optimizer, trial: dict[str, Any]) -> dict[str, Any]:
    ident = {
        "method": opt.name,
        "incremental": opt.problem.incremental,
        "dimensions": opt.problem.dim,
        **opt.settings,
        **trial,
    }
    return json.loads(json.dumps(ident))  # as a checkpoint reads it back (tuples become lists)


def check_run_folder(out: Path | str, *, resume: bool, force: bool, option: str = "--out") -> None:
    """Refuse, before anything is written, to start or resume where it would lose a run.

    Args:
        out: the run folder.
        resume: continue the run there (needs its checkpoint).
        force: start over, even where a run is (its files are removed when the run starts).
        option: the option that named the folder, for messages.

    Raises:
        ConfigError: ``out`` is a file; ``resume`` without a checkpoint (or with an older
            handio's pickled one); a run there, neither resumed nor forced.
    """
    out = Path(out)
    if resume and force:
        raise ConfigError(f"{option} {str(out)!r}: --resume continues the run there, --force starts it over; give one")
    if out.exists() and not out.is_dir():
        raise ConfigError(f"{option} {str(out)!r}: is a file, not a folder")
    present = [name for name in RUN_FILES if (out / name).exists()]
    if resume:
        if (out / CHECKPOINT).exists():
            return
        if (out / OLD_CHECKPOINT).exists():
            raise ConfigError(
                f"{out / OLD_CHECKPOINT}: an older handio's pickled checkpoint, which is no longer read (loading a "
                "pickle can run any code); start the run over with --force, or give another --out"
            )
        raise ConfigError(
            f"{option} {str(out)!r}: no {CHECKPOINT} to resume from; leave out --resume to start a "
            f"run{' (with --force: the folder holds one)' if present else ''}"
        )
    if present and not force:
        raise ConfigError(
            f"{option} {str(out)!r}: holds a learning run ({', '.join(present)}); give --resume to "
            "continue it, --force to start it over, or another folder"
        )


def remove_run_files(out: Path) -> None:
    """Remove a run's files, for ``--force`` (after every check has passed)."""
    for name in RUN_FILES:
        (out / name).unlink(missing_ok=True)


def checkpoint_data(state: RunState) -> dict[str, Any]:
    """What ``checkpoint.json`` holds for the run as it is now, between a tell and the next ask
    (a snapshot: later batches do not change it).
    """
    opt, p = state.optimizer, state.optimizer.problem
    data = {
        "format": FORMAT,
        "version": VERSION,
        "method": opt.name,
        "incremental": p.incremental,
        "settings": opt.settings,
        "trial": state.trial,
        "lower": p.lower.tolist(),
        "upper": p.upper.tolist(),
        "x0": p.x0.tolist(),
        "batches": len(state.log),
        "wall_s": state.wall_s,
        "first_pass_trials": state.first_pass_trials,
        "first_pass_wall_s": state.first_pass_wall_s,
        "versions": dict(state.versions),
        "optimizer": opt.state_dict(),
    }
    return data


def save_checkpoint(out: Path, data: dict[str, Any]) -> None:
    """Write :func:`checkpoint_data` to ``checkpoint.json`` atomically (a killed writer leaves
    the previous one whole).
    """
    atomic_write_json(out / CHECKPOINT, data, indent=None)


def load_checkpoint(path: Path) -> Checkpoint:
    """Read and check ``checkpoint.json``.

    Raises:
        ConfigError: unreadable, not JSON, or a field missing or bad (one line naming it).
    """
    data = load_json(path, "checkpoint")
    if isinstance(data, dict) and data.get("format") == FORMAT and data.get("version") != VERSION:
        raise ConfigError(f"{path}: checkpoint version {data.get('version')!r}; this handio reads {VERSION}")
    try:
        return Checkpoint.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(f"{path}: not a learning checkpoint: {first_problem(exc)}") from None


def first_problem(exc: ValidationError) -> str:
    """The first of a validation's problems, and how many more there are (one line)."""
    errors = exc.errors()
    loc = ".".join(str(p) for p in errors[0]["loc"]) or "<root>"
    got = repr(errors[0].get("input"))
    first = f"{loc}: {errors[0]['msg']} (got {got if len(got) < 60 else got[:57] + '...'})"
    return first + (f" (and {len(errors) - 1} more)" if len(errors) > 1 else "")


def check_same_run(saved: Checkpoint, asked: Optimizer, trial: dict[str, Any], path: Path) -> None:
    """Refuse to resume a checkpoint of another method, other settings, other trials (task,
    frames, adaptive grasping) or another parameter space (gist).

    Without this a resumed run would go on silently with the checkpoint's method, whatever was
    asked, or score its trials differently from the ones before.
    """
    old, new = saved.identity(), _identity(asked, trial)
    differ = [
        f"{k} {old.get(k, '(none)')!r} there, {new.get(k, '(none)')!r} asked"
        for k in dict.fromkeys([*new, *old])
        if old.get(k, "(none)") != new.get(k, "(none)")
    ]
    if not differ:
        q = asked.problem
        differ = [
            f"the parameters' {what} differ (another gist?)"
            for a, what in (("lower", "lower bounds"), ("upper", "upper bounds"), ("x0", "start values"))
            if not np.array_equal(np.array(getattr(saved, a)), getattr(q, a))
        ]
    if differ:
        raise ConfigError(
            f"{path}: the checkpoint is of another run: "
            + "; ".join(differ)
            + "; give another --out, or --force to start this folder over"
        )


def warn_other_software(saved: Checkpoint, path: Path) -> None:
    """Warn when a run resumes under other versions than it started under: it goes on, but its
    further trials are not the ones the run would have had.
    """
    then, now = saved.versions, software_versions()
    differ = [f"{k} {then.get(k, '(none)')} there, {now[k]} here" for k in now if then.get(k) != now[k]]
    if differ:
        warnings.warn(
            f"{path}: the run started under other software ({'; '.join(differ)}); it goes on, "
            "but not as it would have under the first",
            RuntimeWarning,
            stacklevel=3,
        )


def agreeing_log(out: Path, batches: int) -> tuple[bytes, list[dict[str, Any]]]:
    """The log's first ``batches`` lines (as bytes, and read), the ones the checkpoint has.

    Lines after them (batches logged after the last checkpoint, a line torn by a kill) are
    the caller's to drop.

    Raises:
        ConfigError: the log has fewer whole batches than the checkpoint, or a bad line among them.
    """
    path = out / LOG
    data = read_bytes(path, "log") if path.exists() else b""
    lines = data.splitlines(keepends=True)
    kept, entries = lines[:batches], []
    for n, line in enumerate(kept, 1):
        try:
            entry = json.loads(line) if line.endswith(b"\n") else None
        except (json.JSONDecodeError, UnicodeDecodeError):
            entry = None
        if not isinstance(entry, dict) or entry.get("batch") != n:
            raise ConfigError(
                f"{path}: line {n} is not batch {n} of the run, which its checkpoint has "
                f"{batches} of; --force starts the run over"
            )
        entries.append(entry)
    if len(kept) < batches:
        raise ConfigError(
            f"{path}: {len(kept)} batches, its checkpoint {batches}; the log was cut short, --force starts the run over"
        )
    return b"".join(kept), entries
