"""A learning run's log read back: per-iteration curves, where the best score stalled, Fig. 6.10's chart."""

from __future__ import annotations

import io
import json
import math
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from handio.files import atomic_write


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


def plot_learning_curves(runs: Mapping[str, Sequence[dict[str, Any]]], path: Path | str, title: str = "") -> Path:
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
