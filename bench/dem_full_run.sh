#!/usr/bin/env bash
# The thesis's full 2D run on two cores, both codes in one script (issue 18): vibroheap's
# `dem_heap_2d` study from the fill to the figures (fill, settling, the 0.25 s ramp, 5 s, analysis,
# fits, figures) with two threads, once with the default time step (shortest collision present,
# 887 steps per period) and once with the thesis's (time_step_pair = largest_grains, 629 steps per
# period); and LAMMPS's decks of the same experiment (bench/lammps/in.heap2d: the heap, serial, as
# the LAMMPS notes ran it; in.vib2d: 640 steps per period, the 5 s after the ramp, on 2 ranks).
#
#   bash bench/dem_full_run.sh [REPEATS] [OUT]     (defaults 1, runs/bench/dem_full_run; ~7 min a repeat here)
#
# Prints each run's wall time (seconds) and vibroheap's against LAMMPS's build + vibration.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
repeats="${1:-1}"
out="${2:-$root/runs/bench/dem_full_run}"
source "$root/bench/dem_common.sh"
need_lammps
vibroheap="$root/build/vibroheap"
[ -x "$vibroheap" ] || { echo "$vibroheap missing: bash scripts/setup.sh" >&2; exit 2; }
mkdir -p "$out"
mpi=(mpirun --allow-run-as-root -np 2 --bind-to core)
seconds() { /usr/bin/time -f %e -o "$out/time.txt" "$@" >"$out/last.log" 2>&1 || { cat "$out/last.log" >&2; exit 1; }; cat "$out/time.txt"; }

echo "repeat | vibroheap default | vibroheap largest_grains | LAMMPS heap + vibration (2 ranks) | LAMMPS / vibroheap: default, largest_grains"
for r in $(seq 1 "$repeats"); do
  study="$root/studies/dem_heap_2d/study.toml"
  d=$(seconds "$vibroheap" run "$study" --threads 2 --overwrite --out "$out/default_$r")
  t=$(seconds "$vibroheap" run "$study" --threads 2 --overwrite --set time_step_pair=largest_grains --out "$out/largest_$r")
  (cd "$out" && rm -f heap2d.restart)
  b=$(cd "$out" && seconds lmp -in "$root/bench/lammps/in.heap2d" -var pair hh -var seed 4711 -var out heap2d -log heap2d.log)
  v=$(cd "$out" && seconds "${mpi[@]}" lmp -in "$root/bench/lammps/in.vib2d" -var pair hh -var in heap2d.restart -var tv_s 5 -var out vib2d -log vib2d.log)
  awk -v r="$r" -v d="$d" -v t="$t" -v b="$b" -v v="$v" \
    'BEGIN { printf "%d | %.1f | %.1f | %.1f + %.1f = %.1f | %.2f, %.2f\n", r, d, t, b, v, b + v, (b + v) / d, (b + v) / t }'
done
