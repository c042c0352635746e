#!/usr/bin/env bash
# run.sh OUT SECONDS TARGET... - for each target: replay its committed seeds
# (fuzz/corpus/NAME) and what earlier runs found (OUT/corpus/NAME), then fuzz
# for SECONDS. A crash, a leak, a timeout (a hang) or running out of memory
# stops with the target's log tail and a non-zero status; the input that did
# it is saved as OUT/artifacts/NAME-crash-* (or leak-, timeout-, oom-).
set -u
out=$1 secs=$2
shift 2
here=$(cd "$(dirname "$0")" && pwd)
flags=${FUZZ_FLAGS:--rss_limit_mb=1024 -timeout=10 -max_len=8192}
mkdir -p "$out/artifacts"
for t in "$@"; do
  mkdir -p "$out/corpus/$t"
  log=$out/$t.log
  printf '== fuzz %-9s %4s s ' "$t" "$secs"
  if ! ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=1 \
       UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
       "$out/fuzz_$t" $flags -print_final_stats=1 -max_total_time="$secs" \
       -artifact_prefix="$out/artifacts/$t-" "$out/corpus/$t" "$here/corpus/$t" >"$log" 2>&1; then
    echo FAILED
    tail -n 40 "$log"
    echo "fuzz $t: FAILED (full log: $log)" >&2
    exit 1
  fi
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log")
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1)
  echo "ok: $execs executions, $cov, peak rss ${rss} MB"
  echo "{\"target\": \"$t\", \"seconds\": $secs, \"executions\": ${execs:-0}, \"peak_rss_mb\": ${rss:-0}}" >>"$out/fuzz-stats.jsonl"
done
