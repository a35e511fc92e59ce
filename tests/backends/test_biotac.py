"""BioTac: SPI words with per-byte odd parity, error words, sampling frames, the Shadow palm's
view, taring and contact levels, the TactileInterface over an emulated SPI adapter."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from backends.biotac import (
    ERROR_WORDS,
    BiotacContact,
    BiotacTactile,
    BiotacValues,
    BiotacWordError,
    EmulatedSpi,
    PalmTipAssembler,
    SpiBiotacSource,
    decode_frame,
    decode_word,
    encode_word,
    palm_words,
    rotation,
    sampling_frame,
)
from backends.biotac.palm import pair
from backends.biotac.spi import PAC, PDC, TAC, TDC, command_byte, odd_parity_ok
from handio.errors import ConfigError, ProtocolError


@pytest.mark.parametrize(("value", "wire"), [(2048, "8001"), (2593, "a208"), (1, "0108"), (0, "0101"), (4095, "fef8")])
def test_word_vectors_from_the_protocol_notes(value, wire):
    assert encode_word(value).hex() == wire
    assert decode_word(bytes.fromhex(wire)) == value


@given(st.integers(0, 4095))
def test_word_round_trip_and_parity(value):
    word = encode_word(value)
    assert odd_parity_ok(word[0]) and odd_parity_ok(word[1])
    assert decode_word(word) == value


@given(st.integers(0, 4095), st.integers(0, 15))
def test_any_single_bit_flip_is_caught(value, bit):
    word = bytearray(encode_word(value))
    word[bit // 8] ^= 1 << (bit % 8)
    with pytest.raises(BiotacWordError):
        decode_word(bytes(word))


@pytest.mark.parametrize("word", sorted(ERROR_WORDS))
def test_error_words_are_named(word):
    with pytest.raises(BiotacWordError) as info:
        decode_word(word.to_bytes(2, "big"))
    assert info.value.reason == ERROR_WORDS[word]
    assert f"{word:04X}" in str(info.value)


def test_command_bytes_have_odd_parity():
    assert [command_byte(c) for c in (PAC, PDC, TAC, TDC)] == [0x80, 0x83, 0x85, 0x86]
    assert command_byte(17) == 0xA2 and command_byte(40) == 0xD0
    with pytest.raises(ValueError, match="0..63"):
        command_byte(64)


def test_sampling_frames_have_44_and_54_words():
    frame19, frame24 = sampling_frame(19), sampling_frame(24)
    assert len(frame19) == 44 and frame19.count(PAC) == 22 and frame19[0] == 17
    assert len(frame24) == 54 and frame24.count(PAC) == 27 and frame24[:2] == (PAC, 17)
    with pytest.raises(ValueError, match="19 .* or 24"):
        sampling_frame(20)


def _frame_words(electrodes: int, values: dict[int, int]) -> list[bytes]:
    return [encode_word(values.get(ch, 2000 + ch)) for ch in sampling_frame(electrodes)]


@pytest.mark.parametrize("electrodes", [19, 24])
def test_decode_frame(electrodes):
    frame = decode_frame(_frame_words(electrodes, {PDC: 2650, TAC: 2100, TDC: 2900}), electrodes)
    assert (frame.pdc, frame.tac, frame.tdc) == (2650, 2100, 2900)
    assert frame.electrodes.tolist() == [2000 + 16 + n for n in range(1, electrodes + 1)]
    assert len(frame.pac) == (22 if electrodes == 19 else 27) and frame.bad_words == 0


def test_bad_words_keep_the_previous_value_and_are_counted():
    good = decode_frame(_frame_words(19, {PDC: 2650}))
    words = _frame_words(19, {PDC: 3000})
    pdc_at = sampling_frame(19).index(PDC)
    words[pdc_at] = bytes((words[pdc_at][0] ^ 0x10, words[pdc_at][1]))  # parity failure
    words[0] = b"\xa5\x2d"  # insufficient sampling delay, on E1
    frame = decode_frame(words, previous=good)
    assert frame.pdc == 2650 and frame.electrodes[0] == good.electrodes[0]
    assert frame.bad_words == 2


@pytest.mark.parametrize("dead", [b"\xff\xff", b"\x00\x00"])
def test_a_dead_biotac_fails_every_word(dead):
    frame = decode_frame([dead] * 44)
    assert frame.bad_words == 44


def test_wrong_frame_length_is_a_protocol_error():
    with pytest.raises(ProtocolError, match="expected 44 words"):
        decode_frame([encode_word(1)] * 43)


@pytest.mark.parametrize("electrodes", [19, 24])
def test_palm_rotation_covers_every_slow_channel_once(electrodes):
    names = []
    for kind in rotation(electrodes):
        names += [n for n in pair(kind, electrodes) if n is not None]
    assert sorted(names) == sorted(["PDC", "TAC", "TDC"] + [f"E{n}" for n in range(1, electrodes + 1)])
    assert len(rotation(electrodes)) == (11 if electrodes == 19 else 14)


@given(st.integers(0, 2**32 - 1))
def test_palm_words_reassemble_into_the_same_values(seed):
    rng = np.random.default_rng(seed)
    truth = BiotacValues(
        pac=np.array([0]),
        pdc=int(rng.integers(4096)),
        tac=int(rng.integers(4096)),
        tdc=int(rng.integers(4096)),
        electrodes=rng.integers(0, 4096, 19),
    )
    assembler = PalmTipAssembler(19)
    for k, kind in enumerate(rotation(19)):
        assert not assembler.complete
        assembler.feed(palm_words(truth, kind, (k, k + 1)))
    assert assembler.complete
    got = assembler.values()
    assert (got.pdc, got.tac, got.tdc) == (truth.pdc, truth.tac, truth.tdc)
    assert np.array_equal(got.electrodes, truth.electrodes)
    assert len(got.pac) == 22  # two PAC samples per cycle


def test_palm_words_without_valid_bits_change_nothing():
    assembler = PalmTipAssembler(19)
    truth = BiotacValues(pac=np.array([0]), pdc=2600, tac=2000, tdc=2900, electrodes=np.full(19, 2500))
    words = palm_words(truth, 1, (2040, 2041))
    assembler.feed(type(words)(1, 0, 1, 2, 3, 4))  # nothing valid
    assert assembler.values().pdc == 0 and len(assembler.values().pac) == 0
    assembler.feed(type(words)(30, 0xF, 1, 2, 3, 4))  # a type the palm never answers
    assert assembler.bad_words == 1


def _values(pdc: float, electrodes: np.ndarray) -> BiotacValues:
    return BiotacValues(pac=np.array([2040]), pdc=int(pdc), tac=2000, tdc=2900, electrodes=electrodes)


def test_contact_tares_then_grades_pdc_rise():
    contact = BiotacContact(tare_samples=10)
    rest = np.full(19, 2500)
    for _ in range(10):
        assert contact.update(_values(2600, rest)).level == 0
    assert contact.tared and contact.baseline_pdc == 2600
    levels = [contact.update(_values(2600 + rise, rest)).level for rise in (5, 20, 60, 200, 500, 900)]
    assert levels == [0, 1, 2, 3, 4, 5]
    assert contact.update(_values(2700, rest)).pressure == pytest.approx(100)
    contact.tare()
    assert not contact.tared


def test_only_fresh_readings_count_towards_the_tare():
    contact = BiotacContact(tare_samples=3)
    rest = np.full(19, 2500)
    for pdc in (2600, 2602, 2604):
        contact.update(_values(pdc, rest))
        for _ in range(10):  # the same PDC repeated until the next rotation
            contact.update(_values(pdc, rest), fresh=False)
    assert contact.tared and contact.tare_count == 3 and contact.baseline_pdc == 2602
    # A contact that arrives after the tare is measured against the free baseline.
    assert contact.update(_values(2800, rest), fresh=False).level == 3


def test_electrodes_flag_a_light_touch_pdc_misses():
    contact = BiotacContact(tare_samples=1)
    rest = np.full(19, 2500)
    contact.update(_values(2600, rest))
    pressed = rest.copy()
    pressed[:5] -= 200
    assert contact.update(_values(2602, pressed)).level == 1
    pressed[:5] = rest[:5] - 20
    assert contact.update(_values(2602, pressed)).level == 0


def test_contact_rejects_bad_settings():
    with pytest.raises(ConfigError, match="tare_samples"):
        BiotacContact(tare_samples=0)
    with pytest.raises(ConfigError, match="ascend"):
        BiotacContact(thresholds=(10, 5))


def test_tactile_interface_over_an_spi_adapter_with_faults():
    spi = EmulatedSpi(n_sensors=3, seed=4, flip_rate=0.02, dead=(2,))
    tactile = BiotacTactile(SpiBiotacSource(spi, ["FF", "MF", "TH"]), tare_samples=5)
    for _ in range(5):
        readings = tactile.read_tactile()
    assert {r.level for r in readings.values()} == {0}
    spi.forces[0] = 3.0
    readings = tactile.read_tactile()
    assert readings["FF"].level >= 3 and readings["MF"].level == 0
    assert tactile.source.read_biotac(None)["TH"].bad_words == 44
    tactile.close()
    with pytest.raises(Exception, match="after close"):
        tactile.read_tactile()


def test_emulated_spi_answers_error_words():
    spi = EmulatedSpi(n_sensors=1)
    assert spi.transfer(bytes((0x80 | 0x01, 0))) == [b"\xa5\x45"]  # even-parity command
    assert spi.transfer(bytes((command_byte(50), 0))) == [b"\xa5\x58"]  # no such channel


def test_spi_source_needs_one_name_per_sensor():
    with pytest.raises(ConfigError, match="2 names"):
        SpiBiotacSource(EmulatedSpi(n_sensors=3), ["FF", "MF"])


def test_spi_source_names_its_tips_with_the_finger_vocabulary():
    # Readings are keyed by finger up to a state gist's contact.<finger>: a tip named
    # otherwise would never reach a criterion.
    with pytest.raises(ConfigError, match=r"\['index'\] not finger names"):
        SpiBiotacSource(EmulatedSpi(n_sensors=2), ["FF", "index"])
