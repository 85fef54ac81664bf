#!/bin/sh
# The README's main job (scenarios/tillage_blade45.toml) on 2 threads and on 1,
# alone, then with the default thread count and with 1 thread beside one
# CPU-bound neighbour (a shell busy loop): issue 16 item 3 on the main job.
# The bed is settled once first (untimed) so that every timed run starts from
# the same cached bed; every run must print the same drafts.
#   sh tools/bench/run_main_job_threads.sh [build dir]      (about 15 min)
set -eu
T=$(cd "${1:-build}" && pwd)/terron
root=$(cd "$(dirname "$0")/../.." && pwd)
dir=$(mktemp -d)
# Absolute paths, so the copy runs from its own folder (its bed cache included).
sed -e "s#\"table1_soil_calibration.json\"#\"$root/scenarios/table1_soil_calibration.json\"#" \
  -e "s#\"../meshes/flat_blade.stl\"#\"$root/meshes/flat_blade.stl\"#" \
  "$root/scenarios/tillage_blade45.toml" > "$dir/main_job.toml"
cd "$dir"
echo "# $(date -u +%Y-%m-%dT%H:%MZ) $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2), $(nproc) cores"
"$T" run -q main_job.toml -o settle --threads 2 > /dev/null 2>&1
run() {  # label, then terron's extra arguments
  label=$1; shift
  start=$(date +%s.%N)
  env -u OMP_NUM_THREADS "$T" run -q main_job.toml -o out --force "$@" > drafts.txt 2>&1
  end=$(date +%s.%N)
  printf '%-32s %7.1f s   %s\n' "$label" "$(echo "$end - $start" | bc)" \
    "$(grep -o 'at [0-9.]* m/s: draft [0-9.]* N' drafts.txt | tr '\n' ' ')"
}
echo "alone:"
run "2 threads" --threads 2
run "1 thread" --threads 1
run "default" 
echo "beside one busy process:"
( while :; do :; done ) & busy=$!
run "default" 
run "1 thread" --threads 1
kill $busy
rm -rf "$dir"
