#!/usr/bin/env bash
# Dense-bed benchmark, terron against LIGGGHTS 3.8 on the same settled bed, in
# one run: settle once (bench_bed --settle-only, reused when DIR/bed.txt
# exists), then terron on 1 thread, LIGGGHTS on 1 process, terron on 2 threads,
# LIGGGHTS on 2 MPI processes (when mpirun is installed), and a table of
# particle-steps per second and the ratio terron/LIGGGHTS per core count.
#
#   tools/bench/run_bed_vs_liggghts.sh [--particles N] [--steps S] [--out DIR]
#                                      [--bin PATH/TO/bench_bed] [--threads "1 2"]
#
# Builds nothing: expects build/tools/bench/bench_bed (cmake --build build
# --target bench_bed). Exits non-zero when any run failed.
set -u -o pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
particles=50000
steps=2000
out="$root/build/bench_bed"
bin="$root/build/tools/bench/bench_bed"
threads="1 2"
settle_threads="${SETTLE_THREADS:-2}"
while [ $# -gt 0 ]; do
  case "$1" in
    --particles) particles="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) echo "run_bed_vs_liggghts.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
command_line="$0 --particles $particles --steps $steps --out $out --bin $bin --threads \"$threads\""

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

# key=value files written by bench_bed
get() { sed -n "s/^$2=//p" "$1" 2>/dev/null | head -1; }

echo "== settle (or reuse $out/bed.txt)"
OMP_NUM_THREADS="$settle_threads" "$bin" --particles "$particles" --steps "$steps" --out "$out" \
  --settle-only 2>&1 | tee "$out/settle.log" || fail "bench_bed --settle-only"
[ -f "$out/bed_info.txt" ] || { fail "no $out/bed_info.txt"; exit 1; }

run_terron() {  # threads
  local t="$1"
  echo "== terron, $t thread(s)"
  rm -f "$out/terron_threads$t.txt"
  OMP_NUM_THREADS="$t" OMP_PROC_BIND="${OMP_PROC_BIND:-false}" "$bin" --particles "$particles" \
    --steps "$steps" --out "$out" --threads "$t" --time-only 2>&1 | tee "$out/terron_$t.log" \
    || fail "terron on $t thread(s)"
}

# Parses a LIGGGHTS log: loop time, contacts/particle at the first and last
# thermo row, neighbour list builds.
parse_liggghts() {  # log np
  awk -v np="$2" '
    /^Step / { inthermo = 1; for (i = 1; i <= NF; i++) if ($i == "v_cpp") col = i; next }
    /^Loop time of/ { loop = $4; procs = $6; atoms = $NF; inthermo = 0; next }
    inthermo && $1 ~ /^[0-9]+$/ { if (first == "") first = $col; last = $col; next }
    /^Neighbor list builds/ { builds = $NF }
    END {
      if (loop == "") exit 1
      printf "seconds=%s\nprocs=%s\natoms=%s\ncpp_start=%s\ncpp_end=%s\nneighbour_builds=%s\n",
             loop, procs, atoms, first, last, builds
    }' "$1"
}

run_liggghts() {  # np
  local np="$1" log="$out/liggghts_np$1.log"
  echo "== LIGGGHTS, $np process(es)"
  rm -f "$log" "$out/liggghts_np$np.txt"
  local cmd=(liggghts -in "$here/liggghts_bed.in" -var dir "$out" -echo none -screen /dev/null -log "$log")
  if [ "$np" -gt 1 ]; then
    cmd=(mpirun --allow-run-as-root -np "$np" "${cmd[@]}")
  fi
  echo "${cmd[*]}"
  OMP_NUM_THREADS=1 "${cmd[@]}" || { fail "LIGGGHTS on $np process(es) (see $log)"; return; }
  parse_liggghts "$log" "$np" > "$out/liggghts_np$np.txt" || { fail "no loop time in $log"; return; }
  local s; s=$(get "$out/liggghts_np$np.txt" seconds)
  echo "loop time $s s on $np process(es); $(grep -m1 '^Neighbor list builds' "$log")"
}

for t in $threads; do
  run_terron "$t"
  if [ "$have_liggghts" = 1 ]; then
    if [ "$t" -gt 1 ] && [ "$have_mpirun" = 0 ]; then
      echo "== LIGGGHTS, $t processes: skipped, mpirun is not installed"
    else
      run_liggghts "$t"
    fi
  fi
done

info="$out/bed_info.txt"
echo
echo "== dense bed: terron vs LIGGGHTS 3.8 (hooke, tangential history)"
echo "date:     $(date -u '+%Y-%m-%d %H:%M:%S UTC')"
echo "machine:  $(uname -m), $(lscpu | sed -n 's/^Model name:[[:space:]]*//p' | head -1), $(nproc) CPUs"
echo "command:  $command_line"
echo "bed:      $(get "$info" particles) spheres, r 1.0-1.5 mm, dt $(get "$info" dt) s, skin $(get "$info" skin) m, $steps steps"
echo "k_n:      terron mean $(get "$info" kn_terron) N/m (k_s $(get "$info" ks_terron)), LIGGGHTS hooke mean $(get "$info" kn_liggghts) N/m (k_t = k_n, characteristicVelocity $(get "$info" characteristic_velocity) m/s)"
echo "walls:    terron mean k_n $(get "$info" kn_wall_terron) N/m, LIGGGHTS $(get "$info" kn_wall_liggghts) N/m"
printf '%-6s %16s %16s %8s %14s %14s %10s %10s\n' cores terron_psteps/s liggghts_psteps/s ratio terron_c/p liggghts_c/p t_builds l_builds
for t in $threads; do
  tf="$out/terron_threads$t.txt" lf="$out/liggghts_np$t.txt"
  tp=$(get "$tf" particle_steps_per_s) tc=$(get "$tf" contacts_per_particle) tb=$(get "$tf" neighbour_builds)
  lp="-" lc="-" lb="-" ratio="-"
  if [ -f "$lf" ]; then
    ls=$(get "$lf" seconds) la=$(get "$lf" atoms)
    lp=$(awk -v n="$la" -v s="$steps" -v t="$ls" 'BEGIN { printf "%.4g", n * s / t }')
    lc=$(awk -v a="$(get "$lf" cpp_start)" -v b="$(get "$lf" cpp_end)" 'BEGIN { printf "%.3f", (a + b) / 2 }')
    lb=$(get "$lf" neighbour_builds)
    [ -n "$tp" ] && ratio=$(awk -v a="$tp" -v b="$lp" 'BEGIN { printf "%.2f", a / b }')
  fi
  printf '%-6s %16s %16s %8s %14s %14s %10s %10s\n' "$t" "${tp:--}" "$lp" "$ratio" "${tc:--}" "$lc" "${tb:--}" "$lb"
done
echo "(contacts per particle: touching particle-particle pairs, each counted once, mean of first and last step)"
[ "$have_mpirun" = 1 ] || echo "(LIGGGHTS ran serial only: mpirun is not installed)"
exit $failed
