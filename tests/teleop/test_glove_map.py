"""One glove-to-hand map: teleop's 22 x 20 matrix is generated from the §6.3.1 rules the
learner's parameter initialisation reads, so both move a joint the same way for the same glove."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from backends.cyberglove.handmap import GLOVE_ROWS, HAND_COLUMNS, GloveToHandMap, load_hand_map
from gist.action import MetaMotion
from gist.fingers import FINGERS
from gist.params import CHANNELS, build_parameter_space
from handio.config import builtin_config_dir, config_path
from handio.errors import ConfigError
from handio.gloves import load_glove_layout
from handio.learning import load_glove_map, robot_joints
from handio.spec import load_hand_spec

LAYOUT = load_glove_layout("cyberglove_22")


def test_teleop_and_the_learner_read_one_file():
    assert load_hand_map().source == str(config_path("glove_to_hand", "glove_to_shadow.yaml"))
    with pytest.raises(ConfigError):  # the duplicate matrix file is gone
        config_path("gloves", "maps", "thesis_default.txt")


def test_config_folders_are_named_for_what_they_hold():
    """No folder called ``maps`` (there were three, each holding something else); the built-in
    names that CLI options and URL options take resolve as before."""
    from backends.mujoco.hand import load_name_map

    root = builtin_config_dir()
    assert not [p for p in root.rglob("maps") if p.is_dir()]
    assert (root / "glove_to_hand" / "glove_to_shadow.yaml").is_file()  # §6.3.1 glove-to-hand rules
    assert (root / "hands" / "name_maps" / "gymnasium_robotics_shadow.yaml").is_file()  # MuJoCo names
    assert load_hand_map("glove_to_shadow").matrix.shape == (22, 20)  # handio teleop --map NAME
    assert load_glove_map("glove_to_shadow").fingers.keys() == set(FINGERS)
    assert load_name_map("gymnasium_robotics_shadow").model  # mujoco://?name_map=NAME


@pytest.mark.slow
@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-50, 50), min_size=22, max_size=22))
def test_both_consumers_read_the_same_numbers(raw_change):
    """A raw change of every sensor moves each actuator by the same amount through both maps."""
    rules, matrix = load_glove_map(), load_hand_map().matrix
    r = np.array(raw_change)
    teleop = r @ matrix  # a calibration of unit slope: calibrated change = raw change
    for finger, sources in rules.fingers.items():
        chans = LAYOUT.fingers[finger]
        v = {c: getattr(chans, c).sign * r[GLOVE_ROWS.index(getattr(chans, c).sensor)] for c in CHANNELS}
        for src in sources:
            learner = src.sign * sum(v[c] for c in src.channels)
            assert teleop[HAND_COLUMNS.index(src.actuator)] == pytest.approx(learner, abs=1e-9), src.actuator


def test_the_learners_initial_values_follow_the_matrix():
    """Through the learner's own code path: Eq. 6.2's initial change of each actuator equals the
    matrix's target change for the demonstration's channel changes, in rad."""
    rules, matrix = load_glove_map(), load_hand_map().matrix
    spec = load_hand_spec()
    joints = robot_joints(spec, (spec.actuator_lower + spec.actuator_upper) / 2)
    delta = (-4.0, -6.0, 3.0, -5.0)  # v1..v4 of a closing move (label 5: v1, v2 and v3 grow)
    scale = np.radians(1.0 / rules.counts_per_degree)
    for finger in ("TH", "FF", "RF", "LF"):
        motion = MetaMotion(finger, 5, 0, 9, 0.0, 0.5, tuple(-d for d in delta[:2]) + delta[2:])
        space = build_parameter_space([motion], rules, joints, (0, 10), (1.0,))
        chans = LAYOUT.fingers[finger]
        raw = np.zeros(22)
        for c, d in zip(CHANNELS, motion.delta, strict=True):
            raw[GLOVE_ROWS.index(getattr(chans, c).sensor)] = getattr(chans, c).sign * d
        target = raw * scale @ matrix
        for d, name in enumerate(space.actuator):
            if not name or not space.searchable[d]:
                continue
            lo, up = space.gist_lower[d], space.gist_upper[d]
            assert space.x0[d] == pytest.approx(np.clip(target[HAND_COLUMNS.index(name)], lo, up)), name


def test_generated_matrix_round_trips_through_shadows_text_format(tmp_path):
    m = load_hand_map()
    path = tmp_path / "mine.txt"
    path.write_text(m.to_text())
    again = load_hand_map(path)
    assert np.array_equal(again.matrix, m.matrix)
    assert again.matrix[GLOVE_ROWS.index("G_WristPitch"), HAND_COLUMNS.index("WRJ1")] == 1


def test_bad_rules_are_named(tmp_path):
    path = tmp_path / "rules.yaml"
    path.write_text("counts_per_degree: 2.8\nfingers: {FF: {FFJ9: {channels: [v2]}}}\n")
    with pytest.raises(ConfigError, match=r"rules.yaml: fingers.FF.FFJ9 is not a map column"):
        load_hand_map(path)
    path.write_text("counts_per_degree: 2.8\nfingers: {}\nwrist: {WRJ1: {sensor: G_Nope}}\n")
    with pytest.raises(ConfigError, match=r"wrist.WRJ1: sensor 'G_Nope'"):
        load_hand_map(path)
    assert isinstance(GloveToHandMap.from_rules({"counts_per_degree": 1, "fingers": {}}), GloveToHandMap)


def test_the_learner_reads_a_shadow_format_matrix_as_the_same_rules(tmp_path):
    path = tmp_path / "lab_map.txt"
    path.write_text(load_hand_map().to_text())
    assert load_glove_map(path) == load_glove_map()
    # a lab's matrix that flips the ring abduction flips the learner's sign for it
    text = path.read_text().splitlines()
    row = text.index("# G_RingMiddleAb") + 1
    text[row] = text[row].replace("  -1", "   1")
    path.write_text("\n".join(text) + "\n")
    rf = {s.actuator: s for s in load_glove_map(path).fingers["RF"]}
    assert {s.actuator: s.sign for s in load_glove_map().fingers["RF"]}["RFJ4"] == 1
    assert rf["RFJ4"].channels == ("v3",) and rf["RFJ4"].sign == -1


def test_a_column_whose_channels_disagree_is_refused(tmp_path):
    m = load_hand_map()
    matrix = m.matrix.copy()
    matrix[GLOVE_ROWS.index("G_IndexDIJ"), HAND_COLUMNS.index("FFJ0")] = -1
    path = tmp_path / "bad.txt"
    path.write_text(GloveToHandMap(matrix, "bad").to_text())
    with pytest.raises(ConfigError, match=r"column FFJ0: channels .* disagree in sign"):
        load_glove_map(path)


def test_one_finger_vocabulary_from_gist_to_the_files():
    import gist.action
    import gist.fingers
    import handio.gloves
    from handio.recording.gist_files import _Motion

    assert gist.action.FINGERS is gist.fingers.FINGERS == ("TH", "FF", "MF", "RF", "LF")
    assert handio.gloves.FingerName is gist.fingers.FingerName
    assert tuple(LAYOUT.fingers) == gist.fingers.FINGERS
    assert _Motion.model_fields["finger"].annotation is gist.fingers.FingerName  # action gist files
