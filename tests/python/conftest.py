import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
# Import the package from the checkout; the library from the build tree unless
# RACS_LIBRARY says otherwise (make test sets it).
sys.path.insert(0, str(ROOT / "bindings" / "python"))
os.environ.setdefault("RACS_LIBRARY", str(ROOT / "build" / "lib" / "libracs.so.0"))
