"""Calibration (Shadow's YAML format) and the glove-to-hand map."""

from __future__ import annotations

import numpy as np
import pytest

from backends.cyberglove import (
    HAND_COLUMNS,
    GloveCalibration,
    GloveToHandMap,
    load_calibration,
    load_hand_map,
)
from backends.cyberglove.handmap import GLOVE_ROWS
from handio.errors import ConfigError
from handio.gloves import load_glove_layout
from handio.spec import load_hand_spec


def test_piecewise_linear_with_linear_extrapolation():
    cal = GloveCalibration.from_data({"cyberglove_calibration": [["G_A", [[0.5, 45.0], [0.0, 0.0], [1.0, 135.0]]]]})
    # raw counts: 1 -> 0.0, 128 -> 0.5, 255 -> 1.0 (8-bit normalisation (v - 1) / 254)
    got = cal.to_radians(np.array([[1], [64.5], [128], [255]]), ["G_A"], raw_bits=8)
    assert np.allclose(np.degrees(got[:, 0]), [0.0, 22.5, 45.0, 135.0])
    # outside the points: the end segments' slopes, no clamping
    x = np.array([-0.5, 1.5])
    assert np.allclose(np.degrees(cal.sensors["G_A"].radians(x)), [-45.0, 225.0])


def test_12_bit_normalisation():
    cal = GloveCalibration.from_data({"cyberglove_calibration": [["G_A", [[0.0, 0.0], [1.0, 90.0]]]]})
    assert np.degrees(cal.to_radians(np.array([4095.0]), ["G_A"], raw_bits=12)) == pytest.approx(90.0)


@pytest.mark.parametrize(
    ("entries", "message"),
    [
        ([["G_A", [[0.0, 0.0]]]], r"\[0\] \(G_A\): need >= 2"),
        ([["G_A", [[0.1, 0.0], [0.1, 9.0]]]], r"share a raw value"),
        ([["G_A", [[0.0, "x"], [1, 2]]]], r"not numbers"),
        (
            [["G_A", [[0, 0], [1, 1]]], ["G_A", [[0, 0], [1, 1]]]],
            r"\[1\]: sensor 'G_A' calibrated twice",
        ),
        (["G_A"], r"expected \[sensor name"),
    ],
)
def test_calibration_errors_name_the_entry(entries, message):
    with pytest.raises(ConfigError, match=message):
        GloveCalibration.from_data({"cyberglove_calibration": entries}, "cal.yaml")


def test_missing_sensor_is_named():
    cal = GloveCalibration.from_data({"cyberglove_calibration": [["G_A", [[0, 0], [1, 1]]]]}, "c.yaml")
    with pytest.raises(ConfigError, match=r"no calibration for sensor\(s\) \['G_B'\]"):
        cal.to_radians(np.ones((1, 2)), ["G_A", "G_B"])


@pytest.mark.parametrize("layout", ["cyberglove_18", "cyberglove_22", "cyberglove3_22"])
def test_nominal_calibration_covers_every_layout(layout):
    glove = load_glove_layout(layout)
    cal = load_calibration("nominal")
    mid = np.full((1, len(glove.sensors)), (glove.raw_max + 1) / 2)
    assert np.all(np.isfinite(cal.to_radians(mid, glove.sensors, glove.raw_bits)))


def test_thesis_default_map_follows_the_rules():
    m = load_hand_map()
    col = {name: j for j, name in enumerate(HAND_COLUMNS)}
    row = {name: i for i, name in enumerate(GLOVE_ROWS)}
    M = m.matrix
    assert M.shape == (22, 20)
    # rule 4: LFJ5 always 0; rule 2: MFJ4 gets nothing; abductions only feed abductions
    assert not M[:, col["LFJ5"]].any() and not M[:, col["MFJ4"]].any()
    assert M[row["G_MiddleIndexAb"]].nonzero()[0].tolist() == [col["FFJ4"]]
    assert M[row["G_RingMiddleAb"]].nonzero()[0].tolist() == [col["RFJ4"]]
    assert M[row["G_PinkieRingAb"]].nonzero()[0].tolist() == [col["LFJ4"]]
    # rule 3: thumb-index abduction drives both thumb abduction joints
    assert sorted(M[row["G_ThumbAb"]].nonzero()[0]) == [col["THJ3"], col["THJ4"]]
    # rule 1: same place kept; J0 = PIP + DIP
    assert M[row["G_IndexPIJ"], col["FFJ0"]] == M[row["G_IndexDIJ"], col["FFJ0"]] == 1
    assert M[row["G_WristPitch"], col["WRJ1"]] == 1 and not M[row["G_PalmArch"]].any()


def test_map_columns_are_actuators_of_the_hand():
    spec = load_hand_spec("shadow_e_right")
    assert {f"{spec.prefix}{name}" for name in HAND_COLUMNS} == set(spec.actuator_names)


def test_map_targets_for_an_18_sensor_glove():
    glove = load_glove_layout("cyberglove_18")
    x = np.zeros(18)
    x[glove.sensors.index("G_IndexPIJ")] = 0.5
    targets = load_hand_map().target_dict(x, glove.sensors)
    assert targets["FFJ0"] == pytest.approx(0.5) and targets["FFJ3"] == 0.0


def test_map_parse_errors():
    with pytest.raises(ConfigError, match=r"m.txt: line 2: 'f' is not a number"):
        GloveToHandMap.parse("# c\nf\n", "m.txt")
    with pytest.raises(ConfigError, match=r"line 2: 3 columns, earlier rows have 2"):
        GloveToHandMap.parse("1 2\n1 2 3\n", "m.txt")
    with pytest.raises(ConfigError, match=r"is \(2, 2\), expected \(22, 20\)"):
        GloveToHandMap.parse("1 2\n3 4\n", "m.txt")
