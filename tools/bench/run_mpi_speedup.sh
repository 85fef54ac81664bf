#!/usr/bin/env bash
# A calibration over MPI ranks against one rank and against the plain
# (non-MPI) run, in one go: wall seconds of each, the speed-up of 2 ranks
# over 1 (one core per rank: Open MPI's default binding), and whether every
# number of calibration.json (all but the wall-clock times and cache counts)
# is the same to the last bit as the plain run's. Each run starts from an
# empty cache (specimens and cases made anew).
#
#   tools/bench/run_mpi_speedup.sh [CALIBRATION.toml] [--ranks "1 2"]
#
# Default file: tools/bench/mpi/tiny_calibration.toml (about 2 min on 2 cores).
set -u -o pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
terron="$root/build/terron"
file="$here/mpi/tiny_calibration.toml"
ranks="1 2"
while [ $# -gt 0 ]; do
  case "$1" in
    --ranks) ranks="$2"; shift 2 ;;
    *) file="$1"; shift ;;
  esac
done
command -v mpirun > /dev/null || { echo "mpirun not found (apt-get install openmpi-bin)" >&2; exit 1; }
# Open MPI refuses root without these (CI and containers run as root).
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
out="$(mktemp -d)"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $(date -u +%F)"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
run() {  # name, command prefix
  local t0 t1
  t0=$(date +%s.%N)
  $2 "$terron" calibrate "$file" -q -o "$out/$1/out" > /dev/null 2> "$out/$1.err"
  local rc=$?
  t1=$(date +%s.%N)
  if [ $rc -ne 0 ] && [ $rc -ne 3 ]; then echo "FAILED: $1 (exit $rc)"; cat "$out/$1.err"; exit 1; fi
  printf '%-10s %8.1f s  (exit %d)\n' "$1" "$(echo "$t1 - $t0" | bc)" "$rc"
  echo "$t1 - $t0" | bc > "$out/$1.seconds"
}
run plain ""
for n in $ranks; do run "ranks$n" "mpirun -np $n"; done
python3 - "$out" $ranks <<'PY'
import json, sys
out, ranks = sys.argv[1], sys.argv[2:]
def physics(name):
    j = json.load(open(f"{out}/{name}/out/calibration.json"))
    def strip(v):
        if isinstance(v, dict):
            return {k: strip(x) for k, x in v.items()
                    if k not in ("wall_seconds", "seconds", "cases_run", "cases_reused", "reused")}
        if isinstance(v, list):
            return [strip(x) for x in v]
        return v
    return strip(j)
ref = physics("plain")
for n in ranks:
    print(f"ranks{n}: calibration.json {'identical to' if physics('ranks' + n) == ref else 'DIFFERS from'} the plain run's")
t = {n: float(open(f"{out}/ranks{n}.seconds").read()) for n in ranks}
base = t[ranks[0]]
for n in ranks[1:]:
    print(f"speed-up of {n} ranks over {ranks[0]}: {base / t[n]:.2f}")
PY
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
rm -rf "$out"
