#!/bin/sh
# Tillage shortcuts against the full pass on the same scene (BENCHMARKS.md):
# each pass prints its DEM draft, the reference and its wall time.
#   sh tools/bench/run_tillage_shortcuts.sh [build]
set -e
T=${1:-build}/terron
D=tools/bench/tillage_shortcuts
echo "# $(date -u +%Y-%m-%d) $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2)"
# seed2 (a second bed) gives the seed-to-seed spread of the full pass, the
# noise floor against which a shortcut's error is judged; rough: steel sides;
# periodic: no side walls (y wraps), and periodic_wide the same on a bed twice as wide.
for f in full window coarse fast seed2 rough periodic periodic_wide; do
  /usr/bin/time -f "$f: %e s wall" $T run $D/$f.toml -o out/bench/$f --force --threads 1 --quiet
  python3 -c "import json; j=json.load(open('out/bench/$f/summary.json')); print('$f', 'draft %.1f +- %.1f N' % (j['dem']['draft_mean_N'], j['dem']['draft_std_N']), 'particles', j['bin']['particles'], 'steps', j['steps'], 'pass %.1f s' % j['wall_seconds'], 'frozen %.2f' % j['shortcuts']['frozen_fraction_mean'])"
done
