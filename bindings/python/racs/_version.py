# Kept equal to RACS_VERSION_STRING in lib/libracs/include/racs/common.h
# (checked at import and by tests/python/test_common.py).
__version__ = "0.1.0"
