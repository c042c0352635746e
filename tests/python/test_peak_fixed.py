import numpy as np
import pytest

import racs


def test_symmetric_line_centre_and_width():
    line = np.array([0, 0, 10, 60, 100, 60, 10, 0, 0], dtype=np.uint16)
    for method in ("cog", "br4"):
        r = racs.peakfx_find(line, method=method, threshold=5)
        assert r.found and r.pos_q6 == 256 and r.pos_px == 4.0
        assert r.peak == 100 and r.flags == 0
        assert abs(r.width_q6 / 64 - 2.4) < 1 / 64


def test_offset_gaussian():
    x = np.arange(64)
    line = np.round(10 + 3000 * np.exp(-0.5 * ((x - 30.3) / 2.0) ** 2)).astype(np.uint16)
    for method in ("cog", "br4"):
        assert abs(racs.peakfx_find(line, method=method, threshold=20).pos_px - 30.3) < 0.06


def test_nothing_found_and_errors():
    r = racs.peakfx_find(np.zeros(16, np.uint16))
    assert not r.found and r.pos_q6 == -1
    with pytest.raises(racs.RacsError) as e:
        racs.peakfx_find(np.zeros(0, np.uint16))
    assert e.value.name == "RACS_EINVAL"
    with pytest.raises(racs.RacsError):
        racs.peakfx_find(np.ones(8, np.uint16), half_window=0)
    with pytest.raises(racs.RacsError) as e:
        racs.peakfx_find(np.ones(8, np.uint16), threshold=70000)
    assert e.value.name == "RACS_ERANGE"
    with pytest.raises(ValueError):
        racs.peakfx_find(np.ones(8, np.uint16), method="nope")
