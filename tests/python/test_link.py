import struct

import pytest

import racs
from racs import link


def test_round_trip_and_payload_helpers():
    d = link.Decoder()
    wire = link.encode(link.SCAN, 9, link.pack_scan(1000, -250, 20, 2))
    assert wire[-1] == 0 and 0 not in wire[:-1]
    (f,) = d.feed(wire)
    assert (f.type, f.seq) == (link.SCAN, 9)
    assert struct.unpack("<HhHH", f.payload) == (1000, -250, 20, 2)
    assert d.frames_ok == 1 and d.crc_errors == 0


def test_crc_check_value():
    assert link.crc16(b"123456789") == 0x29B1


def test_corruption_and_resync_split_anywhere():
    good = [link.encode(link.FRAME, i, struct.pack("<IIHHBH", i, 1000 * i, 0x8000 + i, 0, 0, 0x4000 + i)) for i in range(4)]
    bad = bytearray(good[1])
    bad[4] ^= 0x01
    stream = b"\x11\x22\x00" + good[0] + bytes(bad) + b"garbage\x00" + good[2] + good[3]
    for cut in range(0, len(stream), 7):          # any chunking gives the same frames
        d = link.Decoder()
        frames = d.feed(stream[:cut]) + d.feed(stream[cut:])
        recs = [link.unpack_frame_record(f.payload) for f in frames]
        assert [r.index for r in recs] == [0, 2, 3]
        assert recs[2].galvo == 0x8003 and recs[2].galvo_b == 0x4003
        assert d.crc_errors == 1
        assert d.format_errors >= 1


def test_frame_intervals_wrap():
    a = link.FrameRecord(0, 0xFFFFFF00, 0, 0)
    b = link.FrameRecord(1, 0x00000100, 0, 0)
    assert link.frame_intervals_s([a, b]) == [pytest.approx(512 * 0.5e-6)]


def test_errors():
    with pytest.raises(racs.RacsError) as e:
        link.encode(link.PING, 0, bytes(33))
    assert e.value.name == "RACS_EINVAL"
    with pytest.raises(racs.RacsError):
        link.encode(300, 0)
    with pytest.raises(ValueError):
        link.unpack_frame_record(b"\x00" * 11)
    assert link.payload_len(link.FRAME) == 15 and link.payload_len(0x55) == -1
    d = link.Decoder()
    d.close()
    d.close()
    with pytest.raises(racs.RacsError):
        d.feed(b"\x00")


def test_module_example_runs():
    import doctest
    assert doctest.testmod(link).failed == 0
