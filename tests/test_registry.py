import re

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
    with pytest.raises(ConfigError, match="fake://\\?tau=fast: option tau='fast': Input should be a valid number"):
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


@pytest.mark.parametrize("value", ["-1", "0", "inf", "nan", "-inf", "1e9"])
def test_fake_hand_time_constant_must_be_positive_and_finite(value):
    # tau=-1 drifted outside the joint limits; tau=0 divided by zero.
    with pytest.raises(ConfigError, match=f"option tau='{value}'"):
        open_hand(f"fake://?tau={value}")
    with pytest.raises(ConfigError, match="FakeHand: option tau="):
        FakeHand(tau=float(value))


@pytest.mark.parametrize(
    "url, name, hint",
    [
        ("fake://?tua=0.1", "tua", "tau"),
        ("mujoco://cylinder?frcition=0.6", "frcition", "friction"),
        ("shadow-can://?chanel=can0", "chanel", "channel"),
        ("shadow-can://?answer_timout=0.1", "answer_timout", "answer_timeout"),
        ("cyberglove:///dev/ttyUSB0?sensor=22", "sensor", "sensors"),
    ],
)
def test_an_unknown_option_is_refused_with_did_you_mean(url, name, hint):
    # mujoco://cylinder?frcition=0.6 used to run the default scene, friction unchanged.
    opener = open_glove if url.startswith("cyberglove") else open_hand
    with pytest.raises(ConfigError, match=rf"unknown option\(s\) \['{name}'\]; did you mean '{hint}'\?"):
        opener(url)


@pytest.mark.parametrize(
    "url, option",
    [
        ("mujoco://cylinder?seed=-1", "seed"),
        ("mujoco://cylinder?seed=1.5", "seed"),
        ("mujoco://cylinder?friction=inf", "friction"),
        ("mujoco://cylinder?friction=0", "friction"),
        ("mujoco://cylinder?object_scale=nan", "object_scale"),
        ("mujoco://cylinder?object_scale=1e9", "object_scale"),
        ("mujoco://cylinder?joint_noise=-0.1", "joint_noise"),
        ("mujoco://cylinder?joint_noise=100", "joint_noise"),
        ("shadow-can://?rate=inf", "rate"),
        ("shadow-can://?rate=1e-300", "rate"),
        ("shadow-can://?rate=0", "rate"),
        ("shadow-can://?answer_timeout=nan", "answer_timeout"),
        ("shadow-can://?answer_timeout=0", "answer_timeout"),
        ("shadow-can://?port=70000", "port"),
        ("shadow-can://?bitrate=-1", "bitrate"),
        ("shadow-can://?tcp_tune=maybe", "tcp_tune"),
        ("cyberglove:///dev/ttyUSB0?rate=inf", "rate"),
        ("cyberglove:///dev/ttyUSB0?init_timeout=nan", "init_timeout"),
        ("cyberglove:///dev/ttyUSB0?reconnect=-1", "reconnect"),
        ("cyberglove:///dev/ttyUSB0?reconnect_interval=inf", "reconnect_interval"),
        ("cyberglove:///dev/ttyUSB0?baud=0", "baud"),
        ("cyberglove:///dev/ttyUSB0?fps=inf", "fps"),
    ],
)
def test_every_backend_bounds_its_numeric_options(url, option):
    opener = open_glove if url.startswith("cyberglove") else open_hand
    value = url.rpartition("=")[2]
    with pytest.raises(ConfigError, match=rf"^{re.escape(url)}: option {option}='{re.escape(value)}': "):
        opener(url)


def test_an_option_given_twice_is_refused():
    with pytest.raises(ConfigError, match=r"option\(s\) \['tau'\] given more than once"):
        open_hand("fake://?tau=0.1&tau=0.2")


def test_a_third_party_backend_declares_its_options_as_a_model():
    from pydantic import Field

    from handio.registry import URLOptions

    class Options(URLOptions):
        rate: float = Field(100.0, gt=0, le=1000)
        verbose: bool = False

    assert parse_url("x://?rate=50&verbose=yes").options(Options) == Options(rate=50.0, verbose=True)
    assert parse_url("x://").options(Options).rate == 100.0
    with pytest.raises(ConfigError, match=r"did you mean 'verbose'"):
        parse_url("x://?verbos=1").options(Options)
    with pytest.raises(ConfigError, match=r"option rate='2000': Input should be less than or equal to 1000"):
        parse_url("x://?rate=2000").options(Options)
