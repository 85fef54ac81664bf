#!/bin/sh
# Speed against error of the calibration (BENCHMARKS.md, "Calibration"): the
# Table 1 calibration at its default fidelity against the same calibration
# with both loadings twice as slow (shear 0.01 m/s, platen 0.01 m/s), which
# share the specimens. The default run is then redone from its cache with
# --reference, so its report.md and calibration.json say how far its fits and
# parameters are from the slower run's.
#   sh tools/bench/run_calibration_fidelity.sh [build] [out]
set -e
B=${1:-build}/terron
OUT=${2:-out/fidelity}
SLOW=$OUT/calibration_table1_slow.toml
mkdir -p "$OUT"
echo "# $(date -u +%Y-%m-%dT%H:%M) $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2)"
sed -e 's/^calibrate = "table1_soil"/calibrate = "table1_soil_slow"/' \
    -e 's/^shear_velocity = 0.02 /shear_velocity = 0.01 /' \
    -e 's/^platen_velocity = 0.02 /platen_velocity = 0.01 /' \
    scenarios/calibration_table1.toml > "$SLOW"
grep -q '^shear_velocity = 0.01 ' "$SLOW" && grep -q '^platen_velocity = 0.01 ' "$SLOW" || {
  echo "run_calibration_fidelity: the rates in scenarios/calibration_table1.toml moved" >&2
  exit 1
}
/usr/bin/time -f "default fidelity: %e s" $B calibrate scenarios/calibration_table1.toml \
  -o "$OUT/table1_soil" --force || true
/usr/bin/time -f "2x slower loading: %e s" $B calibrate "$SLOW" -o "$OUT/table1_soil_slow" \
  --force || true
$B calibrate scenarios/calibration_table1.toml -o "$OUT/table1_soil" --force -q \
  --reference "$OUT/table1_soil_slow/calibration.json" || true
sed -n '/## Against a higher-fidelity run/,/^## Settings/p' "$OUT/table1_soil/report.md"
