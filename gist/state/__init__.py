"""State gist (thesis Chapter 4): meta criteria, the state-action gist script, checking a trial.

The "what happens" half of the model. A *meta criterion* is one qualitative condition on one
signal of one sensor; a *stage* is the interval between two checking moments (the end times of
meta motions, Fig. 4.1); a :class:`StateActionGist` lists the stages with their criteria and,
optionally, the action gist they were read from. The learning stage checks its trials against
such a script (Eq. 6.3).

Samples
    Criteria read named :class:`Signal` s of a :class:`StateSamples` on one time base (see
    :mod:`gist.sync` for putting streams of different rates onto one). Each sample also carries
    its *progress*, the normalised time in [0, 1] of the demonstration or trial: for sample ``j``
    of ``N`` frames it is ``(j + 1) / N``, the controller's frame time (Algorithm 3), so stage
    ``k`` owns the samples with ``end[k-1] < progress <= end[k]``.

Criteria (``kind`` tags the YAML/JSON form)
    ===================  ============  ==========================================================
    kind                 temporal      holds when
    ===================  ============  ==========================================================
    position_kept        continuous    Eq. 4.2: ``sum_i |d_i - d_{i+1}| < threshold`` over the stage
    orientation_kept     continuous    Eq. 4.2 on an (unwrapped) angle, degrees
    position_within      instantaneous every sample within ``radius`` of a reference position
    position_varies      continuous    the 1-D Gaussian MRF labels the stage 1 (down) or 2 (up)
    rotation             continuous    accumulated rotation (Eq. 4.3) has a direction and amounts
                                       (at least / at most, degrees; the stage's or from the start)
    tilt_within          instantaneous the object's axis within ``max_deg`` of its first direction
    contact              instantaneous a fingertip touches (or does not) at every sample
    contact_force        instantaneous a fingertip's force stays within [lower, upper] N
    contact_change       continuous    a fingertip is going to touch / going to leave
    fingertips_holding   instantaneous at least ``min_fingertips`` fingertips touch at every sample
    forces_within        instantaneous every fingertip's force at most ``upper_n`` N (a touch at least
                                       ``lower_n``)
    ===================  ============  ==========================================================

    Every criterion also says, per sample of its stage, whether that sample meets it (``q_i``
    of Eq. 6.3): an instantaneous criterion tests the sample itself; a continuous one tests the
    transition from the stage's start to that sample (see each class). A stage's *fraction* is
    the share of its samples meeting all its criteria: the achievement score ``S_a`` of Eq. 6.3
    when the stage is the first one to fail.

Continuous criteria measure from the last sample of the previous stage (the moment the stage
begins), so a stage's transition is complete even when it is short; the first stage measures
from its own first sample.

Everything here is pure numpy on arrays: no files, no simulator.

Modules: :mod:`~gist.state.samples` (signals on one time base), :mod:`~gist.state.signals` (their
arithmetic), :mod:`~gist.state.criteria` (the base and the object's criteria),
:mod:`~gist.state.contacts` (the fingertips'), :mod:`~gist.state.kinds` (the union of every kind),
:mod:`~gist.state.script` (the state-action gist), :mod:`~gist.state.check` (Eq. 6.3),
:mod:`~gist.state.extract` (criteria from a demonstration) and :mod:`~gist.state.motion` (the
object's twist about its axis, tilt and displacement over a trial).
"""

from __future__ import annotations

from gist.state.check import StageChecker, StageResult, TrialCheck, check_stage, check_trial, stage_bounds
from gist.state.contacts import GAP_SCALE, Contact, ContactChange, ContactForce, FingertipsHolding, ForcesWithin
from gist.state.criteria import (
    CriterionResult,
    OrientationKept,
    PositionKept,
    PositionVaries,
    PositionWithin,
    Rotation,
    Temporal,
    TiltWithin,
)
from gist.state.extract import ExtractionRules, extract_state_gist, frame_times, motions_while, stage_ends
from gist.state.kinds import Criterion, describe_signals
from gist.state.motion import ObjectMotion, object_motion
from gist.state.samples import Signal, SignalKind, StateSamples, frame_progress
from gist.state.script import MotionAnchor, Stage, StateActionGist
from gist.state.signals import accumulated_variation, direction_labels

__all__ = [
    "object_motion",
    "ObjectMotion",
    "TiltWithin",
    "ForcesWithin",
    "FingertipsHolding",
    "Contact",
    "ContactChange",
    "ContactForce",
    "Criterion",
    "CriterionResult",
    "ExtractionRules",
    "GAP_SCALE",
    "MotionAnchor",
    "OrientationKept",
    "PositionKept",
    "PositionVaries",
    "PositionWithin",
    "Rotation",
    "Signal",
    "SignalKind",
    "Stage",
    "StageChecker",
    "StageResult",
    "StateActionGist",
    "StateSamples",
    "Temporal",
    "TrialCheck",
    "accumulated_variation",
    "check_stage",
    "check_trial",
    "describe_signals",
    "direction_labels",
    "extract_state_gist",
    "frame_progress",
    "frame_times",
    "motions_while",
    "stage_bounds",
    "stage_ends",
]
