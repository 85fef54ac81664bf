#!/bin/sh
# A row of issue 17's response matrix: the main job (scenarios/tillage_blade45.toml:
# its blade, soil and 0.10-0.25 m window, the cutting edge at the working depth)
# with one quantity changed, one pass per value, one thread each. Passes with the
# same bin share one bed, made once and cached in out/bench/rows/beds. Prints each
# pass's draft, its standard error (block averages) and the wedge for the soil
# file's and for the bed's measured properties.
#   sh tools/bench/run_tillage_row.sh [build] [axis] ["values"] [mesh]
#   axis: rake (deg; default "30 45 60 75 90"), depth (mm of the cutting edge;
#         "25 50") or speed (m/s; "0.5 1 2 3")
#   mesh: flat_blade.stl (the main job's 6 mm plate, default) or flat_blade_1mm.stl
# The environment changes the rest of the scene (defaults: the main job's):
#   RAKE (deg, 45) and SPEED (m/s, 1) where they are not the axis; SCALE (0.001: the
#   mesh in mm; 0.0015 makes the 150 mm blade 225 mm tall and 1.5x as thick);
#   SOIL_DEPTH and BIN_LENGTH (m; 0.10 and 0.50; a deeper cut needs both larger: the
#   wedge's rupture line reaches d (cot rake + cot beta) ahead of the tool); TAG;
#   SOIL (a calibration.json for the bed's soil; default the main job's, e.g. a copy
#   with bond_softening set); BEDS (beds per pass, 1: the main job's 5 are its own);
#   RADIUS_MIN and RADIUS_MAX (m; the bed's grains, 4e-3 and 5e-3); SEED (the bed's, 1).
set -e
T=${1:-build}/terron
AXIS=${2:-rake}
case $AXIS in
  rake) DEFAULT="30 45 60 75 90" ;;
  depth) DEFAULT="25 50" ;;
  speed) DEFAULT="0.5 1 2 3" ;;
  *) echo "run_tillage_row.sh: axis '$AXIS': expected rake, depth or speed" >&2; exit 2 ;;
esac
VALUES=${3:-$DEFAULT}
MESH=${4:-flat_blade.stl}
RAKE=${RAKE:-45}
SPEED=${SPEED:-1.0}
SCALE=${SCALE:-0.001}
SOIL_DEPTH=${SOIL_DEPTH:-0.10}
BIN_LENGTH=${BIN_LENGTH:-0.50}
TAG=${TAG:-$(basename $MESH .stl)}
SOIL=${SOIL:-$PWD/scenarios/table1_soil_calibration.json}
BEDS=${BEDS:-1}
RADIUS_MIN=${RADIUS_MIN:-4.0e-3}
RADIUS_MAX=${RADIUS_MAX:-5.0e-3}
SEED=${SEED:-1}
O=out/bench/rows
mkdir -p $O
echo "# $(date -u +%Y-%m-%dT%H:%MZ) $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2), $(nproc) cores;" \
  "axis $AXIS, mesh $MESH x $SCALE, rake $RAKE deg, speed $SPEED m/s, bin $BIN_LENGTH x $SOIL_DEPTH m," \
  "grains $RADIUS_MIN-$RADIUS_MAX m, soil $(basename $SOIL), bed seed $SEED, $BEDS bed(s)"
for v in $VALUES; do
  rake=$RAKE; speed=$SPEED; depth=0.05
  case $AXIS in
    rake) rake=$v ;;
    speed) speed=$v ;;
    depth) depth=$(python3 -c "print($v / 1000)") ;;
  esac
  name=${TAG}_${AXIS}_$v
  f=$O/$name.toml
  # Absolute paths: the copy lives away from scenarios/.
  sed -e "s/^till = .*/till = \"$name\"/" -e "s/^seed = .*/seed = $SEED/" -e "s/^rake_angle_deg = .*/rake_angle_deg = $rake/" \
    -e "s/^speed = .*/speed = $speed/" -e "s/^working_depth = .*/working_depth = $depth/" \
    -e "s/^scale = .*/scale = $SCALE/" -e "s/^soil_depth = .*/soil_depth = $SOIL_DEPTH/" \
    -e "s/^length = .*/length = $BIN_LENGTH/" \
    -e "s|^calibration = .*|calibration = \"$SOIL\"|" -e "s/^beds = .*/beds = $BEDS/" \
    -e "s/^radius_min = .*/radius_min = $RADIUS_MIN/" -e "s/^radius_max = .*/radius_max = $RADIUS_MAX/" -e "s|^mesh = .*|mesh = \"$PWD/meshes/$MESH\"|" \
    -e '/^speed_study/d' -e 's/^vtk_every = .*/vtk_every = 0/' scenarios/tillage_blade45.toml > $f
  /usr/bin/time -f "$name: %e s wall" $T run -q $f -o $O/$name --threads 1 --force
  python3 -c "
import json; j = json.load(open('$O/$name/summary.json')); d = j['dem']
m = j.get('reference_measured_bed', {}).get('draft_N', float('nan'))
print('$name: draft %.1f N, se %.1f N%s, spread %.1f N, vertical %.1f N; wedge %.1f N (target soil), %.1f N (bed measured)' % (
    d['draft_mean_N'], d['draft_standard_error_N'], '' if d['draft_standard_error_converged'] else ' (lower bound)',
    d['draft_std_N'], d['vertical_mean_N'], j['reference']['draft_N'], m))"
  # Where the draft acts: the profile's first bin (the heel to one grain radius above the
  # cutting edge) and the rest of the face.
  python3 -c "
import csv; rows = list(csv.DictReader(open('$O/$name/profile.csv')))
edge = float(rows[0]['draft_N']); face = sum(float(r['draft_N']) for r in rows[1:])
print('$name: at the edge %.1f N, on the face %.1f N' % (edge, face))"
done
