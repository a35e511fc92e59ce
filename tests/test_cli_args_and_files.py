import argparse
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from handio.cli_args import finite_float, fraction, port, positive_float, positive_int


@pytest.mark.parametrize("text", ["1_0", " 5", "5 ", "٣", "0x10", "1e3", "", "five"])
def test_integers_are_plain_ascii_digits(text):
    with pytest.raises(argparse.ArgumentTypeError, match="not an integer"):
        positive_int()(text)


@pytest.mark.parametrize(
    ("factory", "text", "why"),
    [
        (positive_int, "0", "must be >= 1"),
        (positive_int, "-5", "must be >= 1"),
        (positive_float, "0", "must be > 0"),
        (positive_float, "nan", "finite"),
        (positive_float, "inf", "finite"),
        (positive_float, "-1e-300", "must be > 0"),
        (fraction, "5", "must be <= 1"),
        (port, "70000", "must be <= 65535"),
        (port, "-1", "must be >= 0"),
    ],
)
def test_bad_values_name_the_bound_and_quote_the_value(factory, text, why):
    with pytest.raises(argparse.ArgumentTypeError, match=why) as info:
        factory()(text)
    assert repr(text) in str(info.value)


@given(st.floats(allow_nan=True, allow_infinity=True))
def test_a_finite_float_is_finite_and_round_trips(x):
    parse = finite_float(-1e6, 1e6)
    try:
        value = parse(repr(x))
    except argparse.ArgumentTypeError:
        assert not math.isfinite(x) or abs(x) > 1e6
    else:
        assert value == x and -1e6 <= value <= 1e6


def test_argparse_turns_a_refusal_into_exit_2_naming_the_option(capsys):
    parser = argparse.ArgumentParser(prog="handio learn")
    parser.add_argument("--budget", type=positive_int())
    with pytest.raises(SystemExit) as info:
        parser.parse_args(["--budget", "0"])
    assert info.value.code == 2
    assert "argument --budget: must be >= 1: '0'" in capsys.readouterr().err


def test_atomic_write_gives_the_mode_a_plain_open_gives_and_keeps_a_replaced_files(tmp_path):
    import os
    import stat

    from handio.files import atomic_write

    plain = tmp_path / "plain.txt"
    plain.write_text("x")
    written = atomic_write(tmp_path / "new.txt", "y")
    assert stat.S_IMODE(written.stat().st_mode) == stat.S_IMODE(plain.stat().st_mode)
    os.chmod(plain, 0o640)
    atomic_write(plain, "z")
    assert stat.S_IMODE(plain.stat().st_mode) == 0o640 and plain.read_text() == "z"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["new.txt", "plain.txt"]  # no temporary left
