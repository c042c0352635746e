#!/usr/bin/env bash
# fresh_clone.sh RUNS [HOGS] - the reliability measurement of docs/reliability.md:
# RUNS times, clone this repository's HEAD into a new folder beside it (so that
# ../shared resolves as it does for the checkout), run the README's `make test`
# there (.ci/run), and append one JSON line per run to fresh-clone-runs.jsonl:
# commit, hogs, exit status, wall seconds, load average at start and end, and
# the first failing test's line. HOGS busy loops (`yes >/dev/null`) run beside
# each run (0 = idle). A run's folder is removed when it passed. Every log line
# starts with the seconds since the run began, so the log shows each stage's
# wall time (docs/reliability.md, "Suite time"); the run's CPU seconds (user +
# system of .ci/run and everything it waited for) go into the JSON line.
set -u
RUNS=${1:?usage: tests/fresh_clone.sh RUNS [HOGS]}
HOGS=${2:-0}
case "$RUNS$HOGS" in *[!0-9]*) echo "usage: tests/fresh_clone.sh RUNS [HOGS] (whole numbers)" >&2; exit 2;; esac
SRC=$(cd "$(dirname "$0")/.." && pwd)
OUT=${FRESH_CLONE_OUT:-$SRC/fresh-clone-runs.jsonl}
COMMIT=$(git -C "$SRC" rev-parse --short HEAD)
pass=0
# prefix each line with the seconds since the run started (bash's SECONDS)
stamp_lines() { local line; SECONDS=0; while IFS= read -r line || [ -n "$line" ]; do printf '%4d %s\n' "$SECONDS" "$line"; done; }
for i in $(seq "$RUNS"); do
  DIR=$(dirname "$SRC")/fresh-$COMMIT-$i
  rm -rf "$DIR"
  git clone -q "$SRC" "$DIR" || exit 1
  pids=()
  for _ in $(seq "$HOGS"); do yes >/dev/null & pids+=($!); done
  load0=$(cut -d' ' -f1 /proc/loadavg)
  t0=$(date +%s)
  # the subshell's children are .ci/run alone: their CPU ticks (fields 16, 17)
  (cd "$DIR" && CI=true bash .ci/run; rc=$?
   awk -v hz="$(getconf CLK_TCK)" '{printf "%d\n", ($16 + $17) / hz}' /proc/$BASHPID/stat >"$DIR.cpu"
   exit $rc) 2>&1 | stamp_lines >"$DIR.log"
  rc=${PIPESTATUS[0]}
  cpu=$(cat "$DIR.cpu" 2>/dev/null || echo 0); rm -f "$DIR.cpu"
  t1=$(date +%s)
  load1=$(cut -d' ' -f1 /proc/loadavg)
  [ ${#pids[@]} -gt 0 ] && kill "${pids[@]}" 2>/dev/null
  first=$(grep -m1 -E '\*\*\*Failed|\*\*\*Timeout|FAILED|Error [0-9]' "$DIR.log" | tr -d '"\\' | cut -c1-160)
  printf '{"commit":"%s","run":%d,"hogs":%d,"exit":%d,"wall_s":%d,"cpu_s":%d,"load_start":%s,"load_end":%s,"first_failure":"%s","cpu":"%s"}\n' \
    "$COMMIT" "$i" "$HOGS" "$rc" $((t1 - t0)) "$cpu" "$load0" "$load1" "$first" \
    "$(lscpu | sed -n 's/^Model name: *//p' | head -1)" | tee -a "$OUT"
  if [ $rc -eq 0 ]; then pass=$((pass + 1)); rm -rf "$DIR"; fi
done
echo "fresh-clone make test: $pass of $RUNS passed (hogs $HOGS, commit $COMMIT)"
[ "$pass" -eq "$RUNS" ]
