#!/usr/bin/env bash
# Dense-bed benchmark, terron against LIGGGHTS 3.8 on the same settled bed, in
# one run: settle once (bench_bed --settle-only; DIR/bed.txt is reused when it
# exists), then, per repetition, terron on 1 thread, LIGGGHTS on 1 process,
# terron on 2 threads, LIGGGHTS on 2 MPI processes (when mpirun is installed),
# and a table of particle-steps per second (best and median of the
# repetitions: shared machines are noisy) and the ratio terron/LIGGGHTS per
# core count.
#
#   tools/bench/run_bed_vs_liggghts.sh [--particles N] [--steps S] [--out DIR]
#       [--bin PATH/TO/bench_bed] [--threads "1 2"] [--repeat R] [--before PATH/TO/bench_bed]
#       [--blade TRIANGLES]
#
# --blade puts bench_bed's moving blade (10 or 2 n^2 triangles) into the bed, the same
# mesh in both codes (LIGGGHTS: fix mesh/surface + move/mesh); the table then also gives
# each code's draft at the end (run_blade_vs_liggghts.sh runs 10 and 20,000).
#
# --before adds an older bench_bed (a build of an earlier commit) to every
# repetition, for a before/after in the same run, with its phase breakdown.
#
# Defaults: 50000 particles, 2000 steps, DIR build/bench_bed, bench_bed from
# build/tools/bench/bench_bed, 3 repetitions. Builds nothing
# (cmake --build build --target bench_bed first). Settling 50,000 spheres
# takes tens of minutes on 2 cores; SETTLE_THREADS (default 2) sets its
# threads. Exits non-zero when any run failed.
set -u -o pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
particles=50000
steps=2000
out="$root/build/bench_bed"
bin="$root/build/tools/bench/bench_bed"
threads="1 2"
repeat=3
before=""
blade=()
settle_threads="${SETTLE_THREADS:-2}"
while [ $# -gt 0 ]; do
  case "$1" in
    --particles) particles="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --repeat) repeat="$2"; shift 2 ;;
    --before) before="$2"; shift 2 ;;
    --blade) blade=(--blade "$2"); shift 2 ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    *) echo "run_bed_vs_liggghts.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
command_line="$0 --particles $particles --steps $steps --out $out --bin $bin --threads \"$threads\" --repeat $repeat${blade[*]:+ ${blade[*]}}"

if [ ! -x "$bin" ]; then
  echo "run_bed_vs_liggghts.sh: $bin not found; build it first: cmake --build build --target bench_bed" >&2
  exit 1
fi
mkdir -p "$out" || exit 1
out="$(cd "$out" && pwd)"
failed=0
fail() { echo "FAILED: $*" >&2; failed=1; }

have_liggghts=1
command -v liggghts >/dev/null 2>&1 || { have_liggghts=0; fail "liggghts is not installed (apt-get install --no-install-recommends liggghts)"; }
have_mpirun=1
command -v mpirun >/dev/null 2>&1 || have_mpirun=0

# key=value files
get() { sed -n "s/^$2=//p" "$1" 2>/dev/null | head -1; }

echo "== settle (or reuse $out/bed.txt)"
OMP_NUM_THREADS="$settle_threads" "$bin" --particles "$particles" --steps "$steps" --out "$out" \
  --settle-only "${blade[@]}" 2>&1 | tee "$out/settle.log" || fail "bench_bed --settle-only"
[ -f "$out/bed_info.txt" ] || { fail "no $out/bed_info.txt"; exit 1; }
rm -f "$out"/terron_t*_r*.txt "$out"/before_t*_r*.txt "$out"/liggghts_np*_r*.txt "$out"/liggghts_np*_r*.log

run_terron() {  # threads rep [binary tag]
  local t="$1" r="$2" b="${3:-$bin}" tag="${4:-terron}"
  echo "== $tag, $t thread(s), repetition $r"
  rm -f "$out/terron_threads$t.txt"
  OMP_NUM_THREADS="$t" "$b" --particles "$particles" --steps "$steps" --out "$out" --threads "$t" \
    --time-only "${blade[@]}" 2>&1 | tee "$out/${tag}_t${t}_r$r.log" || { fail "$tag on $t thread(s)"; return; }
  mv "$out/terron_threads$t.txt" "$out/${tag}_t${t}_r$r.txt" || fail "$tag on $t thread(s) wrote no results"
}

# A LIGGGHTS log as key=value: loop time, contacts per particle at the first
# and last thermo row, neighbour list builds.
parse_liggghts() {  # log steps
  awk -v steps="$2" '
    /^ *Step / { inthermo = 1; for (i = 1; i <= NF; i++) { if ($i == "cpp" || $i == "v_cpp") col = i; if ($i == "draft" || $i == "v_draft") dcol = i }; next }
    /^Loop time of/ { loop = $4; procs = $6; atoms = $12; inthermo = 0; next }
    inthermo && $1 ~ /^[0-9]+$/ { if (first == "") first = $col; last = $col; if (dcol) draft = $dcol; next }
    /^Neighbor list builds/ { builds = $NF }
    END {
      if (loop == "" || loop <= 0) exit 1
      printf "seconds=%s\nprocs=%s\natoms=%s\nparticle_steps_per_s=%.6g\n", loop, procs, atoms, atoms * steps / loop
      printf "contacts_per_particle=%.4f\ncpp_start=%s\ncpp_end=%s\nneighbour_builds=%s\n", (first + last) / 2, first, last, builds
      if (dcol) printf "draft_N=%s\n", draft
    }' "$1"
}

run_liggghts() {  # np rep
  local np="$1" r="$2" log="$out/liggghts_np$1_r$2.log"
  echo "== LIGGGHTS, $np process(es), repetition $r"
  local cmd=(liggghts -in "$here/liggghts_bed.in" -var dir "$out" -echo none -screen /dev/null -log "$log")
  [ "$np" -gt 1 ] && cmd=(mpirun --allow-run-as-root -np "$np" "${cmd[@]}")
  echo "${cmd[*]}"
  OMP_NUM_THREADS=1 "${cmd[@]}" || { fail "LIGGGHTS on $np process(es) (see $log)"; return; }
  parse_liggghts "$log" "$steps" > "$out/liggghts_np${np}_r$r.txt" || { fail "no loop time in $log"; return; }
  if [ ${#blade[@]} -gt 0 ]; then  # the blade's draft, every 100 steps: the second half's mean
    awk -v steps="$steps" '!/^#/ && 2 * $1 > steps { s += $2; n++ } END { if (n) printf "draft_mean_N=%.6g\n", s / n }' \
      "$out/liggghts_draft.txt" >> "$out/liggghts_np${np}_r$r.txt"
  fi
  echo "loop time $(get "$out/liggghts_np${np}_r$r.txt" seconds) s, $(get "$out/liggghts_np${np}_r$r.txt" particle_steps_per_s) particle-steps/s"
}

for r in $(seq 1 "$repeat"); do
  for t in $threads; do
    [ -n "$before" ] && run_terron "$t" "$r" "$before" before
    run_terron "$t" "$r"
    if [ "$have_liggghts" = 1 ]; then
      if [ "$t" -gt 1 ] && [ "$have_mpirun" = 0 ]; then
        echo "== LIGGGHTS, $t processes: skipped, mpirun is not installed"
      else
        run_liggghts "$t" "$r"
      fi
    fi
  done
done

# best and median of a key over files
stats() {  # key files...
  local key="$1"; shift
  for f in "$@"; do [ -f "$f" ] && get "$f" "$key"; done | sort -g | awk '
    { v[NR] = $1 } END { if (NR == 0) { print "- -"; exit } printf "%.4g %.4g\n", v[NR], (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2) }'
}

info="$out/bed_info.txt"
echo
echo "== dense bed: terron vs LIGGGHTS 3.8 (hooke, tangential history), same bed, same dt and skin"
echo "date:     $(date -u '+%Y-%m-%d %H:%M:%S UTC')"
echo "machine:  $(uname -m), $(lscpu | sed -n 's/^Model name:[[:space:]]*//p' | head -1), $(nproc) CPUs, load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "command:  $command_line"
echo "bed:      $(get "$info" particles) spheres, r 1.0-1.5 mm, dt $(get "$info" dt) s, skin $(get "$info" skin) m, $steps steps, $repeat repetitions"
echo "k_n:      terron mean $(get "$info" kn_terron) N/m (k_s $(get "$info" ks_terron)); LIGGGHTS hooke mean $(get "$info" kn_liggghts) N/m (k_t = k_n; characteristicVelocity $(get "$info" characteristic_velocity) m/s)"
echo "walls:    terron mean k_n $(get "$info" kn_wall_terron) N/m, LIGGGHTS $(get "$info" kn_wall_liggghts) N/m"
printf '%-5s %22s %22s %12s %10s %10s %9s\n' cores "terron psteps/s" "LIGGGHTS psteps/s" "ratio" "terron" "LIGGGHTS" "builds"
printf '%-5s %22s %22s %12s %10s %10s %9s\n' "" "best (median)" "best (median)" "best (med)" "c/p" "c/p" "t / L"
for t in $threads; do
  read -r tb tm <<< "$(stats particle_steps_per_s "$out"/terron_t"${t}"_r*.txt)"
  read -r lb lm <<< "$(stats particle_steps_per_s "$out"/liggghts_np"${t}"_r*.txt)"
  tc=$(get "$out/terron_t${t}_r1.txt" contacts_per_particle)
  lc=$(get "$out/liggghts_np${t}_r1.txt" contacts_per_particle)
  tbld=$(get "$out/terron_t${t}_r1.txt" neighbour_builds)
  lbld=$(get "$out/liggghts_np${t}_r1.txt" neighbour_builds)
  ratio="-"
  if [ "$tb" != "-" ] && [ "$lb" != "-" ]; then
    ratio=$(awk -v a="$tb" -v b="$lb" -v c="$tm" -v d="$lm" 'BEGIN { printf "%.2f (%.2f)", a / b, c / d }')
  fi
  printf '%-5s %22s %22s %12s %10s %10s %9s\n' "$t" "$tb ($tm)" "$lb ($lm)" "$ratio" "${tc:--}" "${lc:--}" "${tbld:--} / ${lbld:--}"
done
echo "(c/p: touching particle-particle contacts per particle, each counted once, mean of the first and last step)"
if [ ${#blade[@]} -gt 0 ]; then
  echo "blade:    $(sed -n 's/.*blade  *\([0-9]* triangles, [0-9.]* mm of travel\).*/\1/p' "$out/terron_t${threads%% *}_r1.log")"
  for t in $threads; do
    echo "draft, $t core(s), repetition 1: at the end terron $(get "$out/terron_t${t}_r1.txt" draft_N) N ($(get "$out/terron_t${t}_r1.txt" blade_contacts) contacts), LIGGGHTS $(get "$out/liggghts_np${t}_r1.txt" draft_N) N; mean of the second half terron $(get "$out/terron_t${t}_r1.txt" draft_mean_N) N, LIGGGHTS $(get "$out/liggghts_np${t}_r1.txt" draft_mean_N) N"
  done
fi
if [ -n "$before" ]; then
  echo "before: $before"
  for t in $threads; do
    read -r bb bm <<< "$(stats particle_steps_per_s "$out"/before_t"${t}"_r*.txt)"
    read -r tb tm <<< "$(stats particle_steps_per_s "$out"/terron_t"${t}"_r*.txt)"
    echo "$t thread(s): before $bb ($bm) psteps/s, after $tb ($tm): speed-up $(awk -v a="$tb" -v b="$bb" -v c="$tm" -v d="$bm" 'BEGIN { printf "%.2f (%.2f)", a / b, c / d }')"
  done
  for t in $threads; do
    for who in before terron; do
      echo "phases, $who, $t thread(s), repetition 1:"
      sed -n '/^  phase /,/^  total /p' "$out/${who}_t${t}_r1.log"
    done
  done
fi
[ "$have_mpirun" = 1 ] || echo "(LIGGGHTS ran serial only: mpirun is not installed)"
exit $failed
