#!/bin/sh
# The loading-rate study of the lab tests (BENCHMARKS.md, "Lab tests"): the
# CI-sized shear box (24 x 18 mm, ~550 grains, 30 kPa, cohesionless, phi_mu 1 deg,
# frictionless walls) over 4 mm of shear, and the calibration's compression
# specimen (20 x 40 mm, c_mu = t = 0.5 MPa), each at several rates on 1 thread.
#   sh tools/bench/run_lab_rate_study.sh [build]
set -e
B=${1:-build}/tools/bench/bench_lab_rate
export OMP_NUM_THREADS=1
echo "# $(date -u +%Y-%m-%d) $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2)"
$B shear 0.024 0.018 30e3 0.01 0.02 0.05 0.1 --distance 0.004 --phimu 1 --wallmu 0
$B compression 0.020 0.040 0.5e6 0.005 0.01 0.02 0.05 0.1 --strain 0.03 --phimu 1 --wallmu 0
