"""Writes the committed seed corpora of fuzz/corpus/ (run once; small files).

python fuzz/tools/make_seeds.py  (with RACS_LIBRARY pointing at build/lib/libracs.so.0)
Each seed is a valid input of its target, so the fuzzer starts from inputs
that reach deep into the parser rather than from random bytes."""
import os
import struct
import sys
import tempfile

import numpy as np

import racs
from racs import gridio, link

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "corpus")


def put(target, name, data):
    d = os.path.join(ROOT, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def main():
    # link: a HELLO, a SET_POSITION, a FRAME event, garbage then a STATUS.
    put("link", "hello", link.encode(0x01, 0))
    put("link", "setpos", link.encode(0x02, 7, struct.pack("<H", 32768)))
    put("link", "frame", link.encode(0x90, 200, struct.pack("<IIHH", 5, 123456, 1000, 0)))
    put("link", "garbage_status", b"\x12\x34\xff" + link.encode(0x09, 1))
    put("link", "two", link.encode(0x05, 2, b"\x01") + link.encode(0x0B, 3))

    # peak: parameter bytes then an image with a bright column (rows axis).
    hdr = bytes([0, 0, 0, 20, 0, 12, 0, 3, 1, 64, 8 - 7, 16, 8, 1, 3, 0, 0, 0, 0, 0, 0, 3])
    img = bytearray(16 * 8)
    for r in range(8):
        for c in range(16):
            img[r * 16 + c] = max(0, 220 - 60 * abs(c - 7))
    put("peak", "cog_rows", hdr + bytes(img))
    put("peak", "fir_cols", bytes([5, 1, 0, 10, 0, 4, 4, 2, 1, 64, 12 - 7, 10, 10, 2]) + bytes(range(200)))

    # pack: 8x8 flat container, all inside, one 3x3 item.
    cfg = bytes([7, 7, 3, 0, 0, 1, 0, 4])
    cont = b"".join(bytes([0, 1]) for _ in range(64))
    item = bytes([2, 2]) + b"".join(bytes([0, 8, 1]) for _ in range(9))
    put("pack", "flat8", cfg + cont + item)
    put("pack", "nan_inside", cfg + bytes([255, 1]) + cont[2:] + item)

    tmp = tempfile.mkdtemp()
    # ply: ascii and binary, three points.
    pts = np.array([[0, 0, 0], [1.5, 2, 3], [-1, 4, 0.25]], dtype=float)
    for name, asc in (("ascii", True), ("binary", False)):
        p = os.path.join(tmp, name + ".ply")
        gridio.ply_write(p, pts, ascii=asc)
        put("ply", name, open(p, "rb").read())

    # gridio: PNG (byte 0 even) with its sidecar at the end (length in bytes 1-2); npy (odd).
    z = np.array([[1.0, 2.0, np.nan], [4.0, 5.5, 6.0]])
    p = os.path.join(tmp, "g.png")
    gridio.write_png(p, z, 0.0, 0.0, 1.0, 0.01, 0.0)
    png, js = open(p, "rb").read(), open(p + ".json", "rb").read()
    put("gridio", "png_sidecar", b"\x00" + struct.pack("<H", len(js)) + png + js)
    p = os.path.join(tmp, "g.npy")
    gridio.write_npy(p, z)
    put("gridio", "npy", b"\x01" + open(p, "rb").read())

    # protocol: a whole exchange's requests (byte 0: max_line, byte 1: split).
    reqs = (b"PING\nNGA speed=30 id=n1\r\nSGA mode=local\nPACK id=p\nPLACE\nSTATUS\n"
            b"ABORT\nBULK_DONE\nPACK space=whole\nPACK space=annulus id=q\nQUIT\n")
    put("protocol", "exchange", bytes([200, 17]) + reqs)
    put("protocol", "refetch", bytes([64, 5]) + b"GET_PLACEMENT\nGET_PLACEMENT cycle=12 id=r\n"
        b"get_placement cycle=0\nGET_PLACEMENT cycle=1e3\n")
    put("protocol", "errors", bytes([20, 3]) + b"nga speed=abc\nFOO\nSGA mode=x y\n" + b"A" * 80 + b"\n")

    # config: racsd's own default file and a small one.
    put("config", "small", b"%YAML:1.0\n---\nport: 0\nbind: \"127.0.0.1\"\ncrucible_in: 18.\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
