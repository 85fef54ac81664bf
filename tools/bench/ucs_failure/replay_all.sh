#!/bin/bash
# Replays the compression of the four 20 x 40 mm specimens of five calibrations
# at each one's delivered micro parameters (bench_compression_replay), writing
# curves/<soil>_<specimen hash>.csv. The specimens are the calibrations' own
# caches (OUTPUT_PARENT/specimens of `terron calibrate FILE -o OUTPUT_PARENT/NAME`),
# which are not shipped: give each soil's cache folder as SOIL=DIR.
#   tools/bench/ucs_failure/replay_all.sh build/tools/bench/bench_compression_replay \
#     compacted_clay=... loam=... clay=... table1_seed301=... table1_seed401=...
# Then: python3 tools/bench/ucs_failure/false_peaks.py tools/bench/ucs_failure/curves
set -euo pipefail
replay=$1
shift
here=$(dirname "$0")
# delivered micro parameters: phi_mu [deg], c_mu [Pa], t [Pa], contacts' E [Pa]
declare -A params=(
  [compacted_clay]="7.9293777551501989 150257.57360458374 116704.84733581543 53.9e6"
  [loam]="0.1 680000 567779.58656174049 53.9e6"
  [clay]="0.1 374862.23647296382 972569.55079208012 68850359.857311413"
  [table1_seed301]="0.1 341847.61051588558 1100000 53.9e6"
  [table1_seed401]="0.1 341891.96618503926 916247.57816390961 53.9e6"
)
for arg in "$@"; do
  soil=${arg%%=*} dir=${arg#*=}
  [ -n "${params[$soil]:-}" ] || { echo "replay_all.sh: unknown soil '$soil'" >&2; exit 2; }
  for js in "$dir"/specimen-*.json; do
    # the compression specimens: 20 x 40 mm, 800+ grains (the shear ones hold ~560)
    n=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['particles'])" "$js")
    [ "$n" -gt 800 ] || continue
    h5=${js%.json}.h5 hash=$(basename "$js" .json)
    OMP_NUM_THREADS=1 "$replay" "$h5" ${params[$soil]} > "$here/curves/${soil}_${hash#specimen-}.csv.part"
    mv "$here/curves/${soil}_${hash#specimen-}.csv.part" "$here/curves/${soil}_${hash#specimen-}.csv"
  done
done
