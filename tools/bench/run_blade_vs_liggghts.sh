#!/usr/bin/env bash
# Blade bin, terron against LIGGGHTS 3.8 (issue 16 item 2): bench_bed's bed of
# 20,000 spheres (settled once, DIR/bed/bed.txt), a flat 45-degree blade moving
# through it at 1 m/s as a coarse (10 triangles) and a fine (20,000 triangles)
# mesh of the same rectangle, the same mesh file in both codes (LIGGGHTS:
# fix mesh/surface + move/mesh + wall/gran), each timed as
# run_bed_vs_liggghts.sh times the bed: per repetition terron on 1 and 2
# threads, LIGGGHTS on 1 and 2 MPI processes, best and median.
#
#   tools/bench/run_blade_vs_liggghts.sh [--out DIR] [--particles N] [--steps S]
#       [--repeat R] [--triangles "10 20000"] [--bin PATH/TO/bench_bed]
#
# Defaults: DIR build/bench_blade, 20000 particles, 5000 steps (6.6 mm of
# travel at the bed's time step), 3 repetitions. Builds nothing
# (cmake --build build --target bench_bed first). Exits non-zero when any run failed.
set -u -o pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="$root/build/bench_blade"
particles=20000
steps=5000
repeat=3
triangles="10 20000"
bin="$root/build/tools/bench/bench_bed"
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --particles) particles="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --repeat) repeat="$2"; shift 2 ;;
    --triangles) triangles="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) echo "run_blade_vs_liggghts.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
mkdir -p "$out/bed" || exit 1
# The bed once, without a blade; each mesh's folder then reuses it.
OMP_NUM_THREADS="${SETTLE_THREADS:-2}" "$bin" --particles "$particles" --steps "$steps" \
  --out "$out/bed" --settle-only > "$out/bed/settle.log" 2>&1 \
  || { echo "run_blade_vs_liggghts.sh: settling failed (see $out/bed/settle.log)" >&2; exit 1; }
failed=0
for t in $triangles; do
  mkdir -p "$out/t$t" && ln -sf "$out/bed/bed.txt" "$out/t$t/bed.txt" || exit 1
  bash "$here/run_bed_vs_liggghts.sh" --particles "$particles" --steps "$steps" --out "$out/t$t" \
    --bin "$bin" --repeat "$repeat" --blade "$t" 2>&1 | tee "$out/t$t/run.log"
  [ "${PIPESTATUS[0]}" = 0 ] || failed=1
done
echo
echo "== blade bin: the tables above, one per mesh; the full logs in $out/t*/run.log"
exit $failed
