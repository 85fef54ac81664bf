#!/bin/sh
# Wall time of the default, paper-sized lab tests on 1 and 2 threads
# (BENCHMARKS.md, "Lab tests"). The unconfined compression runs whole; the
# direct shear (16,000 grains, four 20 mm tests) runs 1 mm at one pressure,
# and its steps/s give a test's time. FULL=1 runs the whole default direct
# shear instead, from nothing (a fresh folder, so the specimen is made), with
# the default thread setting: about 1 h on this project's 2-core machine
# (BENCHMARKS.md, "The paper-sized direct shear in an hour").
#   sh tools/bench/run_lab_paper_sizes.sh [build]
#   FULL=1 sh tools/bench/run_lab_paper_sizes.sh [build]
set -e
T=${1:-build}/terron
O=out/bench/lab_paper
echo "# $(date -u +%Y-%m-%d) $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2), $(nproc) cores"
if [ "${FULL:-0}" = 1 ]; then
  F=$(mktemp -d)
  /usr/bin/time -f "direct shear, the whole default test from nothing: %e s" \
    $T run scenarios/direct_shear.toml -o $F/direct_shear
  echo "results in $F/direct_shear"
  exit 0
fi
for th in 2 1; do
  /usr/bin/time -f "compression, $th threads (specimen made or reused included): %e s" \
    $T run scenarios/unconfined_compression.toml -o $O/compression_$th --force --threads $th
  /usr/bin/time -f "shear 1 mm, $th threads (specimen made or reused included): %e s" \
    $T run tools/bench/lab_paper/direct_shear_1mm.toml -o $O/shear_$th --force --threads $th
done
for f in $O/compression_2 $O/compression_1 $O/shear_2 $O/shear_1; do
  python3 -c "
import json; j=json.load(open('$f/summary.json')); s=j['specimen']
t=j.get('tests',[j])[0]
print('$f', 'grains', s.get('particles'), 'reused', s.get('reused'), 'test wall %.1f s' % t['wall_seconds'],
      'steps', t.get('steps'), 'consolidation steps', t.get('consolidation_steps'), 'shear steps', t.get('shear_steps'),
      'shear wall %s s' % t.get('shear_wall_seconds'))"
done
