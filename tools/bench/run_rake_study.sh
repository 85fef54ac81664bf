#!/bin/sh
# The rake row of issue 17's response matrix (run_tillage_row.sh with axis rake):
# the main job's blade, bed and depth (the cutting edge at 50 mm) at several rake
# angles, 1 m/s, one pass each on the same bed, one thread.
#   sh tools/bench/run_rake_study.sh [build] ["rakes in deg"] [mesh]
# mesh: flat_blade.stl (the main job's 6 mm plate, default) or flat_blade_1mm.stl.
exec sh "$(dirname "$0")/run_tillage_row.sh" "${1:-build}" rake "${2:-30 45 60 75 90}" "${3:-flat_blade.stl}"
