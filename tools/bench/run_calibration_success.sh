#!/usr/bin/env bash
# The success rate of a whole calibration (issue 15 item 3): the same file run
# from nothing (each with its own cache) with independent seed sets, one after
# another on this machine's cores. The file's `seed` is replaced by each of
# SEEDS; a calibration's specimens take seeds seed .. seed + 2 replicates - 1,
# so seeds 100 apart share no specimen. Prints per seed set the status, the delivered soil's
# phi and c with their 90 % intervals, the wall time, and at the end the
# fraction verified with its 90 % interval (Wilson's, for a binomial rate).
#
#   tools/bench/run_calibration_success.sh [CALIBRATION.toml] [--seeds "1 101 201 301 401"]
#
# Default file: scenarios/calibration_table1.toml (about 20-30 min a seed set
# on 2 cores). The runs' folders stay in the printed temporary folder.
set -u -o pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
terron="$root/build/terron"
file="$root/scenarios/calibration_table1.toml"
seeds="1 101 201 301 401"
while [ $# -gt 0 ]; do
  case "$1" in
    --seeds) seeds="$2"; shift 2 ;;
    *) file="$1"; shift ;;
  esac
done
grep -q '^seed *=' "$file" || { echo "$file has no top-level 'seed = N' line to replace" >&2; exit 1; }
out="$(mktemp -d)"
echo "file:    $file"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $(date -u '+%F %T UTC')"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg); runs in $out"
for s in $seeds; do
  sed "s/^seed *=.*/seed = $s/" "$file" > "$out/seed$s.toml"
  t0=$(date +%s.%N)
  "$terron" calibrate "$out/seed$s.toml" -q -o "$out/seed$s/out" > /dev/null 2> "$out/seed$s.err"
  rc=$?
  t1=$(date +%s.%N)
  if [ $rc -ne 0 ] && [ $rc -ne 3 ]; then
    echo "seed $s: FAILED (exit $rc): $(tail -1 "$out/seed$s.err")"
    continue
  fi
  python3 - "$out/seed$s" "$s" "$(echo "$t1 - $t0" | bc)" <<'PY'
import glob, json, sys
folder, seed, seconds = sys.argv[1], sys.argv[2], float(sys.argv[3])
path = glob.glob(folder + "/**/calibration.json", recursive=True)[0]
j = json.load(open(path))
d = j["delivered_soil_check"]
def iv(key, scale):
    v = d.get(key)
    return "[%.1f, %.1f]" % (v[0] * scale, v[1] * scale) if isinstance(v, list) else "undefined"
print("seed %s: %-13s phi %.2f deg %s, c %.1f kPa %s, %.0f s" % (
    seed, j["status"], d["friction_angle_deg"], iv("friction_angle_interval90_deg", 1),
    d["cohesion_Pa"] / 1e3, iv("cohesion_interval90_Pa", 1e-3), seconds))
with open(folder + ".status", "w") as f:
    f.write(j["status"] + "\n")
PY
done
python3 - "$out" <<'PY'
import glob, math, sys
st = [open(f).read().strip() for f in sorted(glob.glob(sys.argv[1] + "/*.status"))]
n, k = len(st), sum(s == "verified" for s in st)
if n:
    z = 1.645  # 90 %
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    print("verified: %d of %d (%.0f %%; 90 %% interval %.0f-%.0f %%)" % (
        k, n, 100 * p, 100 * max(0, centre - half), 100 * min(1, centre + half)))
PY
