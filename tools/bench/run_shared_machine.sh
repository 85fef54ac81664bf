#!/usr/bin/env bash
# A settling bed of 8,000 grains (4,557 steps) beside one CPU-bound neighbour
# process: 1 thread; 2 threads with libgomp's long spin at barriers (the old
# default), with terron's bounded spin (GOMP_SPINCOUNT=1000), and sleeping at
# once (passive); and terron's default (bounded spin, threads from the idle
# cores). Then the same without the neighbour. Then a neighbour that starts
# 0.5 s after the run (once it has chosen its threads), on a 4x longer bed:
# 1 thread, 2 threads, and the default, which follows the load while it runs
# (core/thread_governor.hpp); BEFORE=path/to/older/terron adds that binary's
# default for a before/after in the same run.
# Usage: [BEFORE=old/terron] sh tools/bench/run_shared_machine.sh [build dir]   (prints seconds)
set -eu
build=${1:-build}
dir=$(mktemp -d)
python3 - "$dir/bed.toml" "$dir/long_bed.toml" <<'PY'
import re, sys
src = open("tests/scenario_text.hpp").read()
segs = [p.split(')"')[0] for p in src.split('R"(')[1:]]
s = segs[0] + segs[1] + segs[2] + segs[3] + "8000" + segs[4]
s = s.replace("radius = 0.02", "radius = 0.04")
open(sys.argv[1], "w").write(s)
open(sys.argv[2], "w").write(s.replace("duration = 0.004", "duration = 0.016"))
PY
bed="$dir/bed.toml"
run() {  # label, then env/args
  label=$1; shift
  start=$(date +%s.%N)
  env -u OMP_NUM_THREADS -u GOMP_SPINCOUNT -u OMP_WAIT_POLICY "$@" -q "$bed" --force -o "$dir/out" > /dev/null 2>&1
  end=$(date +%s.%N)
  printf '%-40s %6.2f s\n' "$label" "$(echo "$end - $start" | bc)"
}
cases() {
  run "1 thread" "$build/terron" run --threads 1
  run "2 threads, long spin (old default)" env GOMP_SPINCOUNT=300000 "$build/terron" run --threads 2
  run "2 threads, bounded spin (1000)" env GOMP_SPINCOUNT=1000 "$build/terron" run --threads 2
  run "2 threads, passive wait" env OMP_WAIT_POLICY=passive "$build/terron" run --threads 2
  run "default" "$build/terron" run
}
echo "beside one busy process:"
( while :; do :; done ) & busy=$!
cases
kill $busy
echo "alone:"
cases
# The neighbour arrives 0.5 s into each run.
late() {  # label, then env/args
  ( sleep 0.5; exec sh -c 'while :; do :; done' ) & busy=$!
  run "$@"
  kill $busy
}
bed="$dir/long_bed.toml"
echo "neighbour arriving 0.5 s after the start (4x longer bed):"
late "1 thread" "$build/terron" run --threads 1
late "2 threads" "$build/terron" run --threads 2
late "default (follows the load)" "$build/terron" run
if [ -n "${BEFORE:-}" ]; then late "default of $BEFORE" "$BEFORE" run; fi
echo "alone (4x longer bed):"
run "1 thread" "$build/terron" run --threads 1
run "default" "$build/terron" run
rm -rf "$dir"
