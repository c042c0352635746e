import re
import subprocess
from pathlib import Path

import pytest

import racs
from racs import _native

ROOT = Path(__file__).resolve().parents[2]


def test_version_agrees_with_header():
    header = (ROOT / "lib/libracs/include/racs/common.h").read_text()
    m = re.search(r'#define RACS_VERSION_STRING "([^"]+)"', header)
    assert m and racs.library_version() == m.group(1) == racs.__version__


def test_error_carries_status_text():
    with pytest.raises(racs.RacsError) as e:
        racs.check(-1, "racs_peak_find")
    assert e.value.status == -1
    assert e.value.name == "RACS_EINVAL"
    assert "invalid argument" in str(e.value) and "racs_peak_find" in str(e.value)
    assert racs.check(0) == 0
    assert racs.strerror(-9999) == "unknown error"


def exported_symbols():
    out = subprocess.run(["nm", "-D", "--defined-only", _native.lib._name],
                         check=True, capture_output=True, text=True).stdout
    return {line.split()[-1] for line in out.splitlines() if " T " in line}


def test_every_exported_function_is_declared():
    exported = exported_symbols()
    assert all(s.startswith("racs_") for s in exported), "only racs_ symbols may be exported"
    missing = exported - set(_native.SIGNATURES)
    assert not missing, f"C functions without argtypes/restype in the bindings: {sorted(missing)}"
    stale = set(_native.SIGNATURES) - exported
    assert not stale, f"declared but not exported: {sorted(stale)}"
