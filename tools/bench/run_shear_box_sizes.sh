#!/bin/sh
# The shear box size study of issue 15 (BENCHMARKS.md, "Box size" and its
# continuations): the same bonded soil (phi_mu 0.1 deg, c_mu = t = 0.655 MPa
# unless COHESION and TENSILE [Pa] say otherwise, specimens settled at phi_mu) in boxes of diameter D (height 0.75 D) at the
# calibration's pressures, 0.02 m/s and 1.6 mm peak window, 4 mm of shear on
# 24 mm and 6 mm on larger boxes; one `terron run` per (size, seed), one
# thread each (THREADS=2: two threads, on which a test's four pressures run two
# at a time), then each specimen's envelope (tools/bench/bed_soil/fit_envelope.py).
#   sh tools/bench/run_shear_box_sizes.sh [build] [sizes in mm] [seeds]
#   sh tools/bench/run_shear_box_sizes.sh build "24 36 48 70" "1 2 3"
#   COHESION=317.6e3 TENSILE=1015e3 TAG=_t1t sh tools/bench/run_shear_box_sizes.sh build "36" "1 2 3"
# (outputs in out/bench/box_sizes$TAG)
# A 70 mm specimen (about 15,000 grains) took about 1 h to settle and 1 h per
# pressure on one core of this project's machine with the engine of 2026-12-23.
set -e
T=${1:-build}/terron
SIZES=${2:-"24 36 48"}
SEEDS=${3:-"1"}
COHESION=${COHESION:-0.655e6}
TENSILE=${TENSILE:-$COHESION}
THREADS=${THREADS:-1}
O=out/bench/box_sizes${TAG:-}
mkdir -p $O
echo "# $(date -u +%Y-%m-%dT%H:%MZ) $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2), $(nproc) cores"
for d in $SIZES; do
  for s in $SEEDS; do
    f=$O/shear_${d}mm_s$s.toml
    dist=0.006
    [ "$d" = 24 ] && dist=0.004
    sed -e "0,/^name = .*/s//name = \"shear_${d}mm_s$s\"/" -e "s/^seed = .*/seed = $s/" \
      -e "s/^cohesion = [0-9].*/cohesion = $COHESION/" -e "s/^tensile_strength = .*/tensile_strength = $TENSILE/" \
      -e "s/^diameter = .*/diameter = $(awk "BEGIN { print $d / 1000 }")/" \
      -e "s/^height = .*/height = $(awk "BEGIN { print 0.75 * $d / 1000 }")/" \
      -e "s/^shear_distance = .*/shear_distance = $dist/" tools/bench/lab_cases/shear_24mm.toml > $f
    /usr/bin/time -f "$d mm seed $s: %e s" $T run -q $f -o $O/${d}mm_s$s --threads $THREADS --force
    python3 tools/bench/bed_soil/fit_envelope.py $O/${d}mm_s$s/summary.json | tail -2
  done
done
