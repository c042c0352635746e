#!/usr/bin/env bash
# make demo: run the most complete pipeline that exists on the built-in
# simulated rig and say what it did. BUILD is the CMake build folder.
set -eu
build=${1:-build}
out=${RACS_DEMO_OUT:-demo-out}
mkdir -p "$out"
if [ -x "$build/bin/racs-demo" ]; then
  exec "$build/bin/racs-demo" --out "$out"
fi
echo "racs-demo is not built (see examples/pipeline); run 'make' first" >&2
exit 1
