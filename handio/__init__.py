"""handio: one typed hand interface for simulated and real robot hands.

The pieces most scripts need::

    import handio

    with handio.open_hand("mujoco://screw_cap") as hand:          # or "shadow-can://?..."
        plan = handio.load_trial_plan("configs/trials/screw_cap_turn.yaml")
        record = handio.stream_trial(hand, plan, observer=hand)
"""

from handio.clock import Clock, SimClock, WallClock
from handio.controller import MotionCommand, TrialPlan, TrialRecord, load_trial_plan, stream_trial
from handio.interface import GloveInterface, HandInterface, TactileInterface, WorldObserver
from handio.registry import open_glove, open_hand, open_tactile, register_backend
from handio.safety import SafetyConfig, SafetyFilter
from handio.spec import HandSpec, load_hand_spec
from handio.types import GloveSample, HandState, TactileReading, WatchdogState, WorldSample

__version__ = "0.1.0"

__all__ = [
    "Clock",
    "GloveInterface",
    "GloveSample",
    "HandInterface",
    "HandSpec",
    "HandState",
    "MotionCommand",
    "SafetyConfig",
    "SafetyFilter",
    "SimClock",
    "TactileInterface",
    "TactileReading",
    "TrialPlan",
    "TrialRecord",
    "WallClock",
    "WatchdogState",
    "WorldObserver",
    "WorldSample",
    "load_hand_spec",
    "load_trial_plan",
    "open_glove",
    "open_hand",
    "open_tactile",
    "register_backend",
    "stream_trial",
]
