#!/usr/bin/env bash
# LIGGGHTS on drumsim's default scene: particle-steps per second at 1 and 2 MPI processes, with
# LIGGGHTS' own timing breakdown, for comparison with the DEM kernel on the same scene and dt.
#
#   bench/liggghts_bench.sh [seconds of rotation, default 2] [walls: primitive|mesh|both]
#
# drumsim settles the bed and writes the deck (`drumsim run --backend liggghts --export-only`,
# same auto dt as `drumsim run`); the deck then runs with dumps only at its first and last step,
# so the figures are the engine's. Loop time and the Pair/Neigh/Comm/Outpt/Other shares come
# from LIGGGHTS' log (LIGGGHTS 3.8 counts fixes, i.e. walls, gravity and integration, in
# "Other"). Wall time includes start-up (reading the data file and meshes). (The screen output
# goes to a file: LIGGGHTS 3.8 crashes reading a mesh with -screen none.)
# Environment: DRUMSIM (default build/src/cli/drumsim), LIGGGHTS (default liggghts), MPIRUN
# (default mpirun), PROCS (default "1 2"), SCENE (default scenes/yamane1995.toml), REPEAT
# (default 1: runs per configuration, the fastest is printed), KEEP=1 keeps the work directory,
# DEM_BENCH=0 skips the DEM kernel's reference lines at the end. PIN="0 1" runs every
# 1-process LIGGGHTS run and every 1-thread DEM run pinned to each of those CPUs in turn and
# sets them against each other per CPU (label 1@C): on a VM whose vCPUs run at different
# speeds, the ratio otherwise depends on where each engine happened to run.
# PAIRS=N (with PIN) then runs N interleaved pairs per deck and CPU: LIGGGHTS at 1 process and
# at once the DEM at 1 thread, both pinned to that CPU, with each pair's ratio and the median:
# this VM's vCPUs change speed for minutes at a time, which moves two engines measured minutes
# apart differently, but a pair run back to back alike.
# The machine may be shared: the load average is printed with the figures.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
duration=${1:-2}
walls=${2:-both}
drumsim=${DRUMSIM:-$here/build/src/cli/drumsim}
liggghts=${LIGGGHTS:-liggghts}
mpirun=${MPIRUN:-mpirun}
scene=${SCENE:-$here/scenes/yamane1995.toml}
procs_list=${PROCS:-1 2}
repeat=${REPEAT:-1}
pin_list=${PIN:-}

command -v "$liggghts" > /dev/null || { echo "no liggghts: apt-get install liggghts" >&2; exit 2; }
[ -x "$drumsim" ] || { echo "no drumsim at $drumsim: build first (cmake, make)" >&2; exit 2; }
work=$(mktemp -d "${TMPDIR:-/tmp}/drumsim-liggghts-bench.XXXXXX")
[ "${KEEP:-0}" = 1 ] || trap 'rm -rf "$work"' EXIT

# Open MPI: a single process starts no orted daemon (as drumsim runs it; the daemon's fork
# fails now and then while other MPI jobs start and end).
export OMPI_MCA_ess_singleton_isolated=1
mpi_flags=()
if "$mpirun" --version 2>&1 | grep -q "Open MPI"; then
  mpi_flags+=(--oversubscribe)
  [ "$(id -u)" -eq 0 ] && mpi_flags+=(--allow-run-as-root)
fi

case "$walls" in both) wall_list="primitive mesh" ;; *) wall_list=$walls ;; esac

# The runs per engine: each process count, with 1 process (1 thread) once per CPU in PIN.
configs=""
for np in $procs_list; do
  if [ "$np" = 1 ] && [ -n "$pin_list" ]; then
    for c in $pin_list; do configs="$configs 1@$c"; done
  else
    configs="$configs $np"
  fi
done

echo "# LIGGGHTS bench: $(basename "$scene"), ${duration} s of rotation; $(nproc) cores," \
     "load average $(cut -d' ' -f1-3 /proc/loadavg)"
printf "%-10s %5s %7s %6s %8s %8s %14s %14s %6s %6s %6s %6s %6s\n" walls procs steps atoms \
  loop_s wall_s "Mpst/s(loop)" "Mpst/s(wall)" Pair% Neigh% Comm% Outpt% Other%
for w in $wall_list; do
  out=$work/$w
  "$drumsim" run "$scene" -q --backend liggghts --export-only --liggghts-walls "$w" \
    --out "$out" --set simulation.duration="$duration"
  deck=$out/liggghts
  # Engine figures: dump only at the first and the last step.
  steps=$(awk '/^variable nsteps/ {print $4}' "$deck/in.drumsim")
  sed -i "s/^variable dumpevery  equal [0-9]*/variable dumpevery  equal $steps/" "$deck/in.drumsim"
  for config in $configs; do
    np=${config%@*}
    best=""
    for ((r = 1; r <= repeat; r++)); do
      log=log.np$config.$r
      t0=$(date +%s.%N)
      if [ "$np" -gt 1 ]; then
        (cd "$deck" && "$mpirun" -np "$np" "${mpi_flags[@]}" "$liggghts" -in in.drumsim \
          -log "$log" -echo none -screen "screen.np$np")
      elif [ "$config" != "$np" ]; then
        (cd "$deck" && taskset -c "${config#*@}" "$liggghts" -in in.drumsim -log "$log" \
          -echo none -screen "screen.np$np")
      else
        (cd "$deck" && "$liggghts" -in in.drumsim -log "$log" -echo none -screen "screen.np$np")
      fi
      t1=$(date +%s.%N)
      wall=$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')
      loop=$(awk '/^Loop time of/ {print $4}' "$deck/$log")
      if [ -z "$best" ] || awk -v a="$loop" -v b="$best_loop" 'BEGIN { exit !(a < b) }'; then
        best=$log best_loop=$loop best_wall=$wall
      fi
    done
    log=$best
    awk -v w="$w" -v np="$config" -v wall="$best_wall" '
      /^Loop time of/ { loop = $4; steps = $9; atoms = $12 }
      /^Pair  time/   { pair = $6 }  /^Neigh time/ { neigh = $6 }  /^Comm  time/ { comm = $6 }
      /^Outpt time/   { outp = $6 }  /^Other time/ { other = $6 }
      END {
        gsub(/[()]/, "", pair); gsub(/[()]/, "", neigh); gsub(/[()]/, "", comm);
        gsub(/[()]/, "", outp); gsub(/[()]/, "", other);
        printf "%-10s %5s %7d %6d %8.3f %8.3f %14.3f %14.3f %6.1f %6.1f %6.1f %6.1f %6.1f\n",
               w, np, steps, atoms, loop, wall, atoms * steps / loop * 1e-6,
               atoms * steps / wall * 1e-6, pair, neigh, comm, outp, other
      }' "$deck/$log" | tee -a "$work/liggghts.txt"
  done
done

# The DEM kernel on the same scene in the same run, for the ratio (bench/bench_dem.cpp; its own
# settled packing, same auto dt; REPEAT interleaved runs per thread count, the fastest counts).
# With P > 1 processes in the list, each round also runs P independent 1-thread simulations at
# once ("iP"): what this machine gives P threads that never wait for each other, the ceiling the
# P-thread figure is printed against. DEM_BENCH=0 skips it.
dem_bench=${DEM_BENCH_BIN:-$here/build/bench/drumsim_bench}
if [ "${DEM_BENCH:-1}" = 1 ] && [ -x "$dem_bench" ]; then
  max_procs=$(echo $procs_list | tr ' ' '\n' | sort -n | tail -1)
  round=$configs
  [ "$max_procs" -gt 1 ] && round="$round i$max_procs"
  threads=$(for ((r = 1; r <= repeat; r++)); do echo $round; done | tr ' \n' ',,' | sed 's/,*$//')
  echo "# DEM kernel, same scene and dt ($(basename "$dem_bench") --seconds $duration --threads $threads):"
  "$dem_bench" "$scene" --seconds "$duration" --threads "$threads" | tee "$work/dem.txt"
  echo "# Ratios (fastest runs; LIGGGHTS by loop time): DEM at T threads / LIGGGHTS at P processes"
  printf "%-10s %8s %10s %10s %8s\n" walls "T vs P" "DEM M/s" "LIG M/s" ratio
  awk 'FNR == NR { if ($1 != "#" && $1 != "walls") lig[$1 " " $2] = $7; next }
       function rate(   i) { for (i = 1; i < NF; ++i) if ($(i + 1) == "M") return $i + 0 }
       /^dem threads=/ {
         split($2, a, "="); t = a[2]
         if ($3 ~ /^cpu=/) { t = t "@" substr($3, 5); pinned = 1 }
         if (rate() > dem[t]) dem[t] = rate()
       }
       /^dem independent=/ { split($2, a, "="); ind_n = a[2]; if (rate() > ind) ind = rate() }
       END {
         for (k in lig) {
           split(k, w, " "); p = w[2]
           for (t in dem) if (t == p || (p == 1 && t !~ /@/))
             printf "%-10s %4s vs %s %10.3f %10.3f %7.2fx\n", w[1], t, p, dem[t], lig[k], dem[t] / lig[k]
         }
         one = dem[1]; what = "1 thread"
         if (one == 0) {  # pinned: the mean of the fastest 1-thread run on each CPU
           for (t in dem) if (t ~ /^1@/) { one += dem[t]; ++cpus }
           if (cpus > 0) one /= cpus
           what = "the mean of the pinned 1-thread runs"
         }
         if (one > 0 && dem[2] > 0) printf "DEM 2 threads / %s: %.2fx\n", what, dem[2] / one
         if (ind > 0 && dem[ind_n] > 0 && one > 0)
           printf "DEM %d independent 1-thread runs at once: %.3f M (%.2fx 1 thread); %d threads reach %.0f %% of it\n",
                  ind_n, ind, ind / one, ind_n, 100 * dem[ind_n] / ind
       }' "$work/liggghts.txt" "$work/dem.txt" | sort
fi

# Interleaved pairs (PAIRS=N with PIN): the 1-process / 1-thread ratio, measured back to back.
pairs=${PAIRS:-0}
if [ "$pairs" -gt 0 ] && [ -n "$pin_list" ] && [ -x "$dem_bench" ]; then
  echo "# Interleaved pairs: LIGGGHTS at 1 process, then at once the DEM at 1 thread, both pinned" \
       "to the CPU; $pairs pairs per deck and CPU"
  printf "%-10s %4s %5s %10s %10s %8s\n" walls cpu pair "LIG M/s" "DEM M/s" ratio
  : > "$work/pairs.txt"
  for w in $wall_list; do
    deck=$work/$w/liggghts
    for c in $pin_list; do
      for ((k = 1; k <= pairs; k++)); do
        (cd "$deck" && taskset -c "$c" "$liggghts" -in in.drumsim -log log.pair -echo none \
          -screen screen.pair)
        lig=$(awk '/^Loop time of/ { printf "%.4f", $12 * $9 / $4 * 1e-6 }' "$deck/log.pair")
        dem=$("$dem_bench" "$scene" --seconds "$duration" --threads "1@$c" |
              awk '/^dem threads=/ { for (i = 1; i < NF; ++i) if ($(i + 1) == "M") print $i }')
        ratio=$(awk -v a="$dem" -v b="$lig" 'BEGIN { printf "%.2f", a / b }')
        printf "%-10s %4s %5d %10.3f %10.3f %7.2fx\n" "$w" "$c" "$k" "$lig" "$dem" "$ratio"
        echo "$w $c $ratio" >> "$work/pairs.txt"
      done
    done
  done
  echo "# Median ratio per deck and CPU (DEM 1 thread / LIGGGHTS 1 process):"
  for w in $wall_list; do
    for c in $pin_list; do
      awk -v w="$w" -v c="$c" '$1 == w && $2 == c { print $3 }' "$work/pairs.txt" | sort -g |
        awk -v w="$w" -v c="$c" '{ v[NR] = $1 } END {
          m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
          printf "%-10s cpu %s: median %.2fx of %d pairs (%.2f-%.2fx)\n", w, c, m, NR, v[1], v[NR] }'
    done
  done
fi
