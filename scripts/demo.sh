#!/usr/bin/env bash
# make demo: the simulated cell end to end (docs/demo.md). racs-simcell runs
# racsd's cell on the rendered virtual rig with the scanner firmware under
# simavr; scripts/robot_client.py is the robot controller that charges the
# crucible by the §1.2 procedure and writes the report.
#
#   make demo                      short run: 18" crucible (shallow, 180 mm), 30 placed nuggets, pebbles on top
#   make demo FULL=1               the full 36" charge (appendix E factory geometry, through the crown)
#   make demo DEMO_ARGS="..."      extra robot_client.py options (--seed 3, --nuggets 60, ...)
# BUILD is the CMake build folder; RACS_DEMO_OUT (default demo-out) the report folder.
set -eu
build=${1:-build}
out=${RACS_DEMO_OUT:-demo-out}
root=$(cd "$(dirname "$0")/.." && pwd)
py="$root/.venv/bin/python"
simcell="$build/bin/racs-simcell"
runner="$build/bin/fw_pty"
elf="$build/firmware/racs-fw.elf"   # make firmware's image, the one make flash writes
for f in "$simcell" "$runner" "$elf"; do
  [ -x "$f" ] || [ -f "$f" ] || { echo "demo: $f is not built (run 'make' first)" >&2; exit 1; }
done
if [ "${FULL:-0}" = 1 ]; then
  # The full 36" charge is ~1 700 nugget cycles: to finish on 2 cores the camera
  # runs at 500 frames/s (the robot carries the nugget at 500 mm/s: still 1 mm
  # per frame) and the controller's link at 1 Mbaud (a FRAME record is ~21
  # bytes: 115200 baud carries ~500 a second, too few beside the replies, and
  # every scan lost its index frame), the SGA camera has appendix C's 500 x 500 pixels instead of
  # the factory 1000 px scaled to 750, the NGA camera 250 x 250 (as the lab
  # default), and the packed annulus is one wall nugget wide, 60 mm (§4.4:
  # "an annulus of characteristic packable nugget width"; docs/demo.md).
  # The engine updates only the moving bodies' boxes and lets the bodies
  # 150 mm under the top leave it: with ~20 000 bodies Bullet's default
  # (every body's box at every step) costs more than the settles themselves
  # (docs/demo.md, "The full 36\" charge on the engine"; parking the far
  # frozen bodies too, park_margin_mm, is cheaper still but came with more
  # settles that never rest, not yet understood).
  # A settle ends after 2 s of simulated time (the default 4 s): what still
  # moves then is mostly a body creeping in a gap by the wall, and the 4 s
  # settles were a third of the settles' wall time (docs/demo.md).
  # The reference shake of the whole charge (~20 000 bodies as one island)
  # would cost half an hour of CPU by itself: shaken_density_pct is the same
  # population poured to 300 mm in a 36" crucible of its own and shaken 3 s,
  # on the second core while the charge goes on.
  args=(--crucible 36 --fps 500 --speed 500 --baud 1000000 --annulus 60 --shake-s 0 --reference-level-mm 300 --simcell-arg=--sga-px-scale=0.5
        --simcell-arg=--nga-px-scale=0.25 --simcell-arg=--engine=update_all_aabbs=0
        --simcell-arg=--engine=retire_depth_mm=150 --simcell-arg=--engine=settle_max_s=2 --out "$out")
else
  # the bed and the centre fills move the top 10 mm of the charge under each
  # batch (compaction), small nuggets into the top's gaps at the end moving
  # the top 5 mm; each such settle ends when the batch's own nuggets rest.
  # The reference shake (shaken_density_pct: the same bodies shaken, the
  # densest packing of this population in this engine) for 1 s, a third of
  # the client's 3 s default: with its whole-charge settle it costs ~40 of
  # the demo's ~200 CPU s on 2 idle cores (docs/demo.md, "On the rigid-body world")
  args=(--crucible 18 --depth-mm 180 --nuggets 30 --live-mm 10 --pebbles-mm 15 --pebbles-live-mm 5
        --simcell-arg=--engine=settle_on_batch=1 --shake-s 1 --out "$out")
fi
# shellcheck disable=SC2206
extra=(${DEMO_ARGS:-})
echo "== simulated cell: racs-simcell (racsd + rendered rig + firmware under simavr) driven by the robot client"
"$py" "$root/scripts/robot_client.py" --simcell "$simcell" --fw-pty "$runner" --fw-elf "$elf" "${args[@]}" "${extra[@]}"
