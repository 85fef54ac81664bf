#!/usr/bin/env bash
# A settling bed of 8,000 grains (4,557 steps) beside one CPU-bound neighbour
# process: 1 thread; 2 threads with libgomp's long spin at barriers (the old
# default), with terron's bounded spin (GOMP_SPINCOUNT=1000), and sleeping at
# once (passive); and terron's default (bounded spin, threads from the idle
# cores). Then the same without the neighbour.
# Usage: sh tools/bench/run_shared_machine.sh [build dir]   (prints seconds)
set -eu
build=${1:-build}
dir=$(mktemp -d)
python3 - "$dir/bed.toml" <<'PY'
import re, sys
src = open("tests/scenario_text.hpp").read()
segs = [p.split(')"')[0] for p in src.split('R"(')[1:]]
s = segs[0] + segs[1] + segs[2] + segs[3] + "8000" + segs[4]
open(sys.argv[1], "w").write(s.replace("radius = 0.02", "radius = 0.04"))
PY
run() {  # label, then env/args
  label=$1; shift
  start=$(date +%s.%N)
  env -u OMP_NUM_THREADS -u GOMP_SPINCOUNT -u OMP_WAIT_POLICY "$@" -q "$dir/bed.toml" --force -o "$dir/out" > /dev/null 2>&1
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
rm -rf "$dir"
