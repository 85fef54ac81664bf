#!/usr/bin/env bash
# Cost against particle count: the dense bed of bench_bed at several sizes,
# settled once each (DIR_N/bed.txt reused when present), then timed on 1 and
# 2 threads, best of REPEAT; prints particle-steps/s, ns per contact-step and
# the peak memory per particle.
#   tools/bench/run_bed_scaling.sh [--sizes "10000 20000 50000 100000"] [--steps S]
#       [--repeat R] [--dir-prefix /tmp/bed]   (each size in PREFIX<N>)
set -u -o pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
bin="$here/../../build/tools/bench/bench_bed"
sizes="10000 20000 50000 100000"; steps=1000; repeat=2; prefix=/tmp/bed
while [ $# -gt 0 ]; do
  case "$1" in
    --sizes) sizes="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --repeat) repeat="$2"; shift 2 ;;
    --dir-prefix) prefix="$2"; shift 2 ;;
    *) echo "run_bed_scaling.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
echo "date: $(date -u '+%Y-%m-%d %H:%M:%S UTC'); machine: $(lscpu | sed -n 's/^Model name:[[:space:]]*//p' | head -1), $(nproc) CPUs"
printf '%-9s %-8s %16s %14s %14s\n' particles threads "psteps/s (best)" "ns/contact" "bytes/particle"
for n in $sizes; do
  d="$prefix$n"; mkdir -p "$d"
  [ -f "$d/bed.txt" ] || OMP_NUM_THREADS=2 "$bin" --particles "$n" --steps "$steps" --out "$d" --settle-only > "$d/settle.log" 2>&1 || { echo "settling $n failed" >&2; exit 1; }
  for t in 1 2; do
    best=0; ns=0; mem=0
    for r in $(seq 1 "$repeat"); do
      out=$(OMP_NUM_THREADS=$t "$bin" --particles "$n" --steps "$steps" --out "$d" --threads "$t" --time-only) || exit 1
      ps=$(echo "$out" | sed -n 's/^  particle-steps\/s *//p')
      if awk -v a="$ps" -v b="$best" 'BEGIN { exit !(a > b) }'; then
        best=$ps; ns=$(echo "$out" | sed -n 's/^  ns per contact-step *\([0-9.]*\).*/\1/p')
        mem=$(echo "$out" | sed -n 's/.*(\([0-9]*\) bytes per particle.*/\1/p')
      fi
    done
    printf '%-9s %-8s %16s %14s %14s\n' "$n" "$t" "$best" "$ns" "$mem"
  done
done
