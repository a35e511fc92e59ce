import pytest

from handio.errors import BackendNotAvailableError, ConfigError
from handio.registry import available_backends, open_glove, open_hand, parse_url, register_backend
from handio.testing import FakeHand


def test_built_in_backends_are_found_through_entry_points():
    found = available_backends()
    assert found["mujoco"] == "backends.mujoco:MujocoHand"
    assert found["shadow-can"] == "backends.shadow_can:ShadowCanHand"
    assert found["cyberglove"] == "backends.cyberglove:CyberGlove"


def test_open_hand_by_url_passes_options():
    with open_hand("fake://?tau=0.2") as hand:
        assert isinstance(hand, FakeHand) and hand.tau == 0.2


def test_unknown_scheme_suggests_the_closest():
    with pytest.raises(BackendNotAvailableError, match="did you mean 'mujoco'"):
        open_hand("mujuco://screw_cap")


def test_bad_option_names_the_option_and_value():
    with pytest.raises(ConfigError, match="option tau='fast' is not a valid float"):
        open_hand("fake://?tau=fast")


def test_url_without_scheme_is_explained():
    with pytest.raises(ConfigError, match="has no scheme"):
        parse_url("screw_cap")


def test_a_hand_is_not_a_glove():
    with pytest.raises(ConfigError, match="is a FakeHand, not a GloveInterface"):
        open_glove("fake://")


def test_runtime_registration_and_failed_imports():
    register_backend("broken", "no_such_module:Hand")
    with pytest.raises(BackendNotAvailableError, match="could not be imported"):
        open_hand("broken://x")
    register_backend("fake2", "handio.testing:FakeHand")
    with open_hand("fake2://") as hand:
        assert hand.read().positions.shape == (24,)
