"""The host <-> scanner-controller link codec (racs/link.h, docs/firmware-protocol.md).

Frames are encoded and decoded by the same C source the firmware runs, so a
lab script speaks exactly the controller's protocol:

>>> from racs import link
>>> wire = link.encode(link.SET_POSITION, 7, link.pack_set_position(40000))
>>> d = link.Decoder()
>>> [(f.type, f.seq, link.unpack_u16(f.payload)) for f in d.feed(b"\\x13\\x37\\x00" + wire)]
[(2, 7, 40000)]
>>> d.format_errors
1
"""
from __future__ import annotations

import ctypes
import struct
from typing import Any, Dict, Iterable, List, Tuple, Union
from dataclasses import dataclass

from . import _native
from ._handle import Handle
from .errors import STATUS as _STATUS, RacsError, check

_c = ctypes
_native.declare({
    "racs_link_payload_len": (_c.c_int, [_c.c_int]),
    "racs_link_crc16": (_c.c_uint16, [_c.c_char_p, _c.c_size_t, _c.c_uint16]),
    "racs_link_encode": (_c.c_int, [_c.c_int, _c.c_int, _c.c_char_p, _c.c_size_t,
                                    _c.c_void_p, _c.c_size_t, _c.POINTER(_c.c_size_t)]),
    # static-storage form for C callers (the firmware); Python uses create/destroy
    "racs_link_decoder_init": (None, [_c.c_void_p]),
    "racs_link_decoder_create": (_c.c_int, [_c.POINTER(_c.c_void_p)]),
    "racs_link_decoder_destroy": (None, [_c.c_void_p]),
    "racs_link_decoder_push": (_c.c_int, [_c.c_void_p, _c.c_uint8]),
    "racs_link_decoder_feed": (_c.c_int, [_c.c_void_p, _c.c_char_p, _c.c_size_t,
                                          _c.POINTER(_c.c_size_t)]),
    "racs_link_decoder_type": (_c.c_int, [_c.c_void_p]),
    "racs_link_decoder_seq": (_c.c_int, [_c.c_void_p]),
    "racs_link_decoder_len": (_c.c_int, [_c.c_void_p]),
    "racs_link_decoder_payload": (_c.c_void_p, [_c.c_void_p]),
    "racs_link_decoder_count": (_c.c_long, [_c.c_void_p, _c.c_int]),
})
_lib = _native.lib

PROTOCOL_VERSION = 1
MAX_PAYLOAD = 32
MAX_FRAME = MAX_PAYLOAD + 6

# message types (racs/link.h)
HELLO, SET_POSITION, SCAN, STOP, LASER, LIMITS = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06
GET_SETTING, SET_SETTING, STATUS, LINE_MODE, PING, SELECT = 0x07, 0x08, 0x09, 0x0A, 0x0B, 0x0C
ACK, NAK, HELLO_REPLY, STATUS_REPLY, SETTING_REPLY = 0x80, 0x81, 0x82, 0x83, 0x84
FRAME, FAULT, LINE, SCAN_DONE = 0x90, 0x91, 0x92, 0x93
FRAME_GATE = 0x01   # FRAME flags: the camera gate was high at this edge
# setting ids
SET_BAUD, SET_OUTPUT, SET_LIMIT_LO, SET_LIMIT_HI, SET_HOST_TIMEOUT_MS = 1, 2, 3, 4, 5
SET_VSYNC_RISING, SET_LINE_THRESHOLD, SET_LINE_PERIOD_US = 6, 7, 8
# fault codes
FAULT_INTERLOCK, FAULT_HOST_TIMEOUT, FAULT_WATCHDOG = 1, 2, 3
FAULT_SETTINGS, FAULT_RX_OVERFLOW, FAULT_FRAME_DROP = 4, 5, 6

TICK_S = 0.5e-6  # one frame-timestamp tick (Timer1 at 16 MHz / 8)


def payload_len(msg_type: int) -> int:
    """Payload length the protocol requires for a type, or -1 for an unknown type."""
    n: int = _lib.racs_link_payload_len(int(msg_type))
    return n


def crc16(data: bytes, crc: int = 0xFFFF) -> int:
    """CRC-16/CCITT-FALSE as the frames use it."""
    data = bytes(data)
    value: int = _lib.racs_link_crc16(data, len(data), crc & 0xFFFF)
    return value


def encode(msg_type: int, seq: int, payload: bytes = b"") -> bytes:
    """One wire frame (COBS, CRC, trailing 0x00)."""
    payload = bytes(payload)
    out = (_c.c_uint8 * MAX_FRAME)()
    n = _c.c_size_t()
    check(_lib.racs_link_encode(int(msg_type), int(seq), payload or None, len(payload), out,
                                MAX_FRAME, _c.byref(n)), "racs_link_encode")
    return bytes(out[: n.value])


@dataclass(frozen=True)
class Frame:
    """One decoded frame: message type, sequence number and payload."""
    type: int
    seq: int
    payload: bytes


class Decoder(Handle):
    """Streaming decoder: feed it any chunk of received bytes, get whole frames.

    Corrupted or malformed frames are counted (crc_errors, format_errors) and
    skipped; the decoder resynchronises at the next 0x00 by itself."""
    _destroy = "racs_link_decoder_destroy"

    def __init__(self) -> None:
        h = _c.c_void_p()
        check(_lib.racs_link_decoder_create(_c.byref(h)), "racs_link_decoder_create")
        self._h = h





    def _handle(self) -> Any:
        if not self._h:
            raise RacsError(_STATUS["RACS_ESTATE"], "Decoder is closed")
        return self._h

    def feed(self, data: bytes) -> List[Frame]:
        """Decode a chunk of received bytes; the whole frames it completed, in order."""
        h = self._handle()
        data = bytes(data)
        frames: List[Frame] = []
        pos = 0
        used = _c.c_size_t()
        while pos < len(data):
            chunk = data[pos:]
            rc = _lib.racs_link_decoder_feed(h, chunk, len(chunk), _c.byref(used))
            pos += used.value
            if rc == 0:
                n = _lib.racs_link_decoder_len(h)
                p = _lib.racs_link_decoder_payload(h)
                frames.append(Frame(_lib.racs_link_decoder_type(h), _lib.racs_link_decoder_seq(h),
                                    _c.string_at(p, n) if n else b""))
            elif rc == _STATUS["RACS_EAGAIN"]:  # chunk used up
                break
            # RACS_ECRC / RACS_EFORMAT: counted by the decoder, keep going
        return frames

    @property
    def frames_ok(self) -> int:
        """Frames decoded intact so far."""
        return self._count(0)

    def _count(self, which: int) -> int:
        n: int = _lib.racs_link_decoder_count(self._handle(), which)
        return n

    @property
    def crc_errors(self) -> int:
        """Frames dropped for a CRC mismatch."""
        return self._count(1)

    @property
    def format_errors(self) -> int:
        """Frames dropped as malformed (bad COBS, wrong length, unknown type)."""
        return self._count(2)


# ---- payloads (little-endian, docs/firmware-protocol.md) ----
def unpack_u16(p: bytes) -> int:
    """The little-endian uint16 at the start of a payload."""
    value: int = struct.unpack_from("<H", p)[0]
    return value


def pack_set_position(word: int) -> bytes:
    """SET_POSITION payload: the 16-bit galvo word."""
    return struct.pack("<H", word)


def pack_scan(start: int, step: int, count: int, frames_per_step: int = 1) -> bytes:
    """SCAN payload: start word, signed step, step count, frames per step."""
    return struct.pack("<HhHH", start, step, count, frames_per_step)


def pack_limits(lo: int, hi: int) -> bytes:
    """Soft-limit payload: lowest and highest allowed galvo word."""
    return struct.pack("<HH", lo, hi)


def pack_set_setting(setting_id: int, value: int) -> bytes:
    """SET_SETTING payload: setting id (SET_*) and its 32-bit value."""
    return struct.pack("<BI", setting_id, value)


@dataclass(frozen=True)
class FrameRecord:
    """A FRAME record: frame index, VSYNC timestamp, the galvo word of that exposure (channel A),
    drops so far, flags (FRAME_GATE: the camera gate was high, a frame of the scan program),
    the channel-B galvo word."""
    index: int
    ticks: int      # 32-bit, 0.5 us
    galvo: int      # word on channel A's outputs during this exposure
    drops: int
    flags: int = 0
    galvo_b: int = 32768

    @property
    def time_s(self) -> float:
        """The timestamp in seconds."""
        return self.ticks * TICK_S


def unpack_frame_record(p: bytes) -> FrameRecord:
    """Decode a FRAME payload."""
    if len(p) != payload_len(FRAME):
        raise ValueError(f"a FRAME payload is {payload_len(FRAME)} bytes, not {len(p)}")
    return FrameRecord(*struct.unpack("<IIHHBH", p))


def unpack_ack(p: bytes) -> Tuple[int, int]:
    """(command type, racs status)"""
    kind, status = struct.unpack("<Bb", p)
    return int(kind), int(status)


def unpack_status(p: bytes) -> Dict[str, int]:
    """Decode a STATUS_REPLY payload."""
    flags, galvo, frames, drops, faults, rx_err, lo, hi = struct.unpack("<BHIHHHHH", p)
    return dict(flags=flags, galvo=galvo, frames=frames, drops=drops, faults=faults,
                rx_errors=rx_err, limit_lo=lo, limit_hi=hi)


def unpack_line(p: bytes) -> Dict[str, Union[int, float]]:
    """Decode a LINE record (the co-processor's stripe position in 1/64 px)."""
    index, ticks, pos_q6, peak, status = struct.unpack("<IIiHb", p)
    return dict(index=index, ticks=ticks, pos_q6=pos_q6, pos_px=pos_q6 / 64.0, peak=peak, status=status)


def frame_intervals_s(records: Iterable[FrameRecord]) -> List[float]:
    """Time between successive frames (the thesis' on-line NGA timing, §3.3.3),
    from the 32-bit timestamps with wrap-around."""
    recs = list(records)
    return [((b.ticks - a.ticks) & 0xFFFFFFFF) * TICK_S for a, b in zip(recs, recs[1:])]
