#!/usr/bin/env bash
# make demo: run the most complete pipeline that exists on the built-in
# simulated rig and say what it did. BUILD is the CMake build folder.
set -eu
build=${1:-build}
out=${RACS_DEMO_OUT:-demo-out}
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
if [ -x "$build/bin/racs-demo" ]; then
  exec "$build/bin/racs-demo" --out "$out"
fi
# racsd on its simulated rig, driven by a robot client over TCP.
exec "$root/.venv/bin/python" "$root/scripts/demo_cell.py" --racsd "$build/bin/racsd" --out "$out" \
  --nuggets "${DEMO_NUGGETS:-30}"
