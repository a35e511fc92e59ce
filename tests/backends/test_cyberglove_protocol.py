"""Packetizers and encoders on byte strings: no port, no threads."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from backends.cyberglove.protocol import (
    ClassicPacketizer,
    Glove3Packetizer,
    TimeCode,
    decode_timestamp,
    encode_classic,
    encode_glove3,
    encode_timestamp,
    period_command,
    period_words,
)

VALUES = [(i * 11) % 250 + 2 for i in range(22)]  # 1..255, none equal to 'S'/'G'
VALUES = [v if v not in (ord("S"), ord("G")) else v + 1 for v in VALUES]


def records(n: int, **kw) -> list[bytes]:
    return [encode_classic([(v + k) % 200 + 1 for v in VALUES], **kw) for k in range(n)]


def test_classic_record_layout():
    rec = encode_classic(VALUES, ticks=0x00FF0000, status=0x05)
    assert rec[0:1] == b"S" and rec[-1] == 0 and len(rec) == 1 + 22 + 5 + 1 + 1
    assert 0 not in rec[:-1]  # a record is NUL-free until its end
    assert rec[-2] == 0x85  # bit 7 always set


@pytest.mark.parametrize("ticks", [0, 1, 0x100, 0x01000000, 0xFFFFFFFF, 0x00010001])
def test_timestamp_roundtrip_never_holds_nul(ticks):
    raw = encode_timestamp(ticks)
    assert 0 not in raw and len(raw) == 5
    assert decode_timestamp(raw) == ticks


def test_classic_rejects_zero_value():
    with pytest.raises(ValueError, match=r"values\[3\]: 0 outside 1..255"):
        encode_classic([5, 5, 5, 0])


def test_classic_clean_stream():
    p = ClassicPacketizer(22, timestamp=True, status=True)
    stream = b"".join(records(5, ticks=1234, status=1))
    out = p.feed(stream)
    assert len(out) == 5
    assert out[0].values.tolist() == [(v + 0) % 200 + 1 for v in VALUES]
    assert out[0].ticks == 1234 and out[0].status == 0x81
    assert p.stats.dropped == p.stats.garbage_bytes == p.stats.resyncs == 0


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(1, 40), min_size=1, max_size=30))
def test_classic_any_chunking_gives_the_same_records(cuts):
    stream = b"".join(records(6, status=0))
    p = ClassicPacketizer(22, status=True)
    got, pos = [], 0
    for c in cuts:
        got += p.feed(stream[pos : pos + c])
        pos += c
    got += p.feed(stream[pos:])
    assert [r.values.tolist() for r in got] == [
        r.values.tolist() for r in ClassicPacketizer(22, status=True).feed(stream)
    ]
    assert len(got) == 6


def test_classic_garbage_before_record_is_skipped_and_counted():
    p = ClassicPacketizer(22)
    recs = records(2)
    out = p.feed(b"\x01\x02\x03" + recs[0] + recs[1])
    assert len(out) == 2
    assert p.stats.garbage_bytes == 3 and p.stats.resyncs == 1 and p.stats.dropped == 0


def test_classic_garbage_with_nul_is_garbage():
    p = ClassicPacketizer(22)
    out = p.feed(b"\x99\x00\x98" + records(1)[0])
    assert len(out) == 1 and p.stats.garbage_bytes == 2


def test_classic_inserted_and_dropped_byte_drop_the_record():
    p = ClassicPacketizer(22)
    a, b, c = records(3)
    inserted = a[:10] + b"\x61" + a[10:]
    dropped = b[:10] + b[11:]
    out = p.feed(inserted + dropped + c)
    assert [r.values.tolist() for r in out] == [ClassicPacketizer(22).feed(c)[0].values.tolist()]
    assert p.stats.dropped == 2


def test_classic_truncated_record_mid_stream_drops_only_it():
    p = ClassicPacketizer(22)
    a, b = records(2)
    out = p.feed(a[:12] + b)
    assert len(out) == 1 and out[0].values.tolist() == ClassicPacketizer(22).feed(b)[0].values.tolist()
    assert p.stats.dropped == 1 and p.stats.garbage_bytes == 0


def test_classic_truncated_record_at_stream_end_is_flushed_as_dropped():
    p = ClassicPacketizer(22)
    a, b = records(2)
    assert len(p.feed(a + b[:12])) == 1
    assert p.pending == 12
    assert p.flush() == 12 and p.stats.dropped == 1 and p.pending == 0


def test_classic_zero_inside_splits_and_drops():
    p = ClassicPacketizer(22)
    a, b = records(2)
    bad = a[:5] + b"\x00" + a[6:]
    out = p.feed(bad + b)
    assert len(out) == 1 and p.stats.dropped == 1 and p.stats.garbage_bytes == len(a) - 7


@pytest.mark.parametrize("code", ["g", "s"])
def test_classic_error_records(code):
    p = ClassicPacketizer(22, status=True)
    out = p.feed(encode_classic(VALUES, status=1, error=code))
    assert len(out) == 1 and out[0].error == code


def test_classic_status_without_bit7_is_misaligned():
    p = ClassicPacketizer(22, status=True)
    rec = bytearray(encode_classic(VALUES, status=1))
    rec[-2] = 0x01
    assert p.feed(bytes(rec)) == [] and p.stats.dropped == 1


def test_classic_endless_garbage_is_bounded():
    p = ClassicPacketizer(22)
    p.feed(b"\x55" * 10_000)
    assert p.pending <= 4 * (23 + 2) and p.stats.garbage_bytes >= 10_000 - 100


def test_classic_18_sensors():
    p = ClassicPacketizer(18)
    out = p.feed(encode_classic(VALUES[:18]) + encode_classic(VALUES))  # a 22 record is wrong
    assert len(out) == 1 and len(out[0].values) == 18


# -- CyberGlove III ---------------------------------------------------------------------------
def g3(k: int, divider: int = 1) -> bytes:
    return encode_glove3([100 + 7 * i + k for i in range(22)], TimeCode.from_index(k * divider, 30, 4))


def test_timecode_roundtrip():
    for index in (0, 1, 3, 4, 119, 120, 30 * 4 * 3600 + 5):
        assert TimeCode.from_index(index, 30, 4).index(30, 4) == index
    assert TimeCode(1, 2, 3, 4, 1).encode() == b"01:02:03:04:1S"


def test_glove3_record_is_61_bytes_and_oai_layout():
    import struct

    rec = g3(5)
    assert len(rec) == 61 and rec.endswith(b"\r\n\x00")
    # OpenAI's struct: 14 pad bytes, 22 big-endian uint16, 3 pad bytes.
    values = struct.unpack(">xxxxxxxxxxxxxxHHHHHHHHHHHHHHHHHHHHHHxxx", rec)
    assert list(values) == [100 + 7 * i + 5 for i in range(22)]


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(1, 80), min_size=1, max_size=20))
def test_glove3_any_chunking(cuts):
    stream = b"".join(g3(k) for k in range(5))
    p = Glove3Packetizer()
    got, pos = [], 0
    for c in cuts:
        got += p.feed(stream[pos : pos + c])
        pos += c
    got += p.feed(stream[pos:])
    assert [r.timecode.index(30, 4) for r in got] == [0, 1, 2, 3, 4]
    assert p.stats.garbage_bytes == p.stats.dropped == 0


def test_glove3_noise_between_records_is_garbage():
    p = Glove3Packetizer()
    out = p.feed(g3(0) + b"nS" + g3(1) + b"e1S" + g3(2))
    assert len(out) == 3 and p.stats.garbage_bytes == 5 and p.stats.dropped == 0


def test_glove3_over_range_and_zero_values_drop():
    p = Glove3Packetizer()
    bad = [100] * 22
    bad[3] = 0x1000
    zero = [100] * 22
    zero[4] = 0
    tc = TimeCode(0, 0, 0, 0, 0)
    out = p.feed(encode_glove3(bad, tc) + encode_glove3(zero, tc) + g3(1))
    assert len(out) == 1 and p.stats.dropped == 2


def test_glove3_truncated_and_misaligned_drop():
    p = Glove3Packetizer()
    a, b, c, d = g3(0), g3(1), g3(2), g3(3)
    out = p.feed(a[:40] + b + c[:30] + c[31:] + d)
    assert [r.timecode.index(30, 4) for r in out] == [1, 3]
    assert p.stats.dropped == 2


def test_glove3_truncated_at_end_is_flushed():
    p = Glove3Packetizer()
    p.feed(g3(0) + g3(1)[:20])
    assert p.flush() == 20 and p.stats.dropped == 1


def test_glove3_leftovers_at_open():
    p = Glove3Packetizer()
    out = p.feed(g3(0)[25:] + g3(1))
    assert len(out) == 1 and p.stats.garbage_bytes == 36


def test_period_words_match_vistas_table():
    assert period_words(100) == (1152, 1)
    assert period_words(10) == (11520, 1)
    assert period_words(1) == (57600, 2)
    assert period_command(1152, 1) == b"T\x80\x04\x01\x00"
    with pytest.raises(ValueError, match="rate"):
        period_words(0.5)


def test_arrays_are_ints():
    out = ClassicPacketizer(22).feed(encode_classic(VALUES))
    assert out[0].values.dtype == np.int64
