"""Charts of trials (with the ``viz`` extra): joint trajectories and contact levels.

The figure is the kind the thesis shows in Fig. 6.12-6.13: one panel of actuator targets and
positions over time, one of fingertip contact levels, and, when the trial observed the object, its
twist about its own axis with the tilt of that axis (:func:`handio.recording.trials.trial_object_motion`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gist.optional import require_matplotlib
from handio.controller import TrialRecord
from handio.recording.trials import trial_object_motion
from handio.spec import HandSpec


def plot_trial(record: TrialRecord, spec: HandSpec, path: Path, title: str = "") -> Path:
    """Write a PNG of a trial: actuator trajectories, contact levels and the object's twist and tilt.

    Args:
        record: the trial.
        spec: the hand (actuator names and fingers).
        path: where the PNG goes.
        title: figure title.
    """
    plt = require_matplotlib()
    t = record.times - record.times[0] if record.n_frames else record.times
    has_angle = bool(record.world)
    rows = 3 if has_angle else 2
    fig, axes = plt.subplots(rows, 1, figsize=(10, 2.8 * rows + 1), sharex=True)
    positions = np.array([spec.actuator_positions(s.positions) for s in record.states])
    moving = np.flatnonzero(np.ptp(record.sent, axis=0) > 1e-3) if record.n_frames else np.zeros(0, dtype=int)
    colours = plt.get_cmap("tab20")
    for k, a in enumerate(moving):
        c = colours(k % 20)
        axes[0].plot(t, np.degrees(record.sent[:, a]), "--", color=c, lw=1)
        axes[0].plot(t, np.degrees(positions[:, a]), color=c, lw=1.5, label=spec.actuator_names[a])
    axes[0].set_ylabel("angle (deg)\n-- target, — measured")
    axes[0].legend(fontsize=7, ncol=4, loc="upper left")
    for finger in spec.finger_names:
        levels = [s.tactile[finger].level if finger in s.tactile else 0 for s in record.states]
        axes[1].step(t, levels, where="post", label=finger)
    axes[1].set_ylabel("contact level")
    axes[1].set_ylim(-0.2, 5.2)
    axes[1].legend(fontsize=8, ncol=5, loc="upper left")
    if has_angle:
        motion = trial_object_motion(record)
        axes[2].plot(t, motion.twist_deg, color="k", label="twist about its axis")
        axes[2].plot(t, motion.tilt_deg, "--", color="0.5", label="tilt of its axis")
        axes[2].set_ylabel("object (deg)")
        axes[2].legend(fontsize=8, loc="upper left")
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
