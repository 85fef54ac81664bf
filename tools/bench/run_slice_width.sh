#!/bin/sh
# Slice-width convergence of the main job (issue 17 item 2): the main job's
# bin and 45 deg blade (scenarios/tillage_blade45.toml) with periodic slices of
# other widths, the 1 m/s pass on several beds each (`beds`), no speed study
# and no VTK; prints the draft per metre of width over the beds with its
# standard error. The 200 mm blade spans slices up to about 0.18 m.
#   sh tools/bench/run_slice_width.sh [build] ["width:beds ..."]
#   sh tools/bench/run_slice_width.sh build "0.05:5 0.15:3"
# Bins are kept in out/bench/slice/beds (a rerun reuses them).
set -eu
T=$(cd "${1:-build}" && pwd)/terron
CASES=${2:-"0.05:5 0.15:3"}
root=$(cd "$(dirname "$0")/../.." && pwd)
O=$root/out/bench/slice
mkdir -p "$O"
echo "# $(date -u +%Y-%m-%dT%H:%MZ) $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2), $(nproc) cores"
for c in $CASES; do
  w=${c%%:*}
  b=${c##*:}
  f=$O/slice_$w.toml
  sed -e "s#\"table1_soil_calibration.json\"#\"$root/scenarios/table1_soil_calibration.json\"#" \
    -e "s#\"../meshes/flat_blade.stl\"#\"$root/meshes/flat_blade.stl\"#" \
    -e "s/^till = .*/till = \"slice_$w\"/" -e "s/^width = .*/width = $w/" \
    -e "s/^speed_study = .*//" -e "s/^vtk_every = .*/vtk_every = 0/" -e "s/^beds = .*/beds = $b/" \
    "$root/scenarios/tillage_blade45.toml" > "$f"
  /usr/bin/time -f "slice $w m, $b beds: %e s" "$T" run -q "$f" -o "$O/slice_$w" --force
  python3 - "$O/slice_$w/summary.json" "$w" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); w = float(sys.argv[2])
b = j.get("beds")
if b:
    print("width %.3f m: draft %.1f N +- %.1f over %d beds = %.0f +- %.0f N/m; per bed %s" % (
        w, b["draft_mean_N"], b["draft_standard_error_N"], b["count"], b["draft_mean_N"] / w,
        b["draft_standard_error_N"] / w, [round(p["draft_mean_N"], 1) for p in b["per_bed"]]))
else:
    print("width %.3f m: draft %.1f N (one bed) = %.0f N/m" % (w, j["dem"]["draft_mean_N"], j["dem"]["draft_mean_N"] / w))
print("  reference (wedge, target soil) %.1f N = %.0f N/m; tool width %.3f m; grains %d" % (
    j["reference"]["draft_N"], j["reference"]["draft_N"] / j["tool"]["width_m"], j["tool"]["width_m"], j["bin"]["particles"]))
PY
done
