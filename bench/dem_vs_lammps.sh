#!/usr/bin/env bash
# vibroheap's DEM against LAMMPS on the same heaps, same drive, same dt and skin (each with its own rebuild rule: docs/dem.md)
# (issue 6). Prints particle-steps per second for both codes, 1 and 2 cores, and the ratios.
#
#   bash bench/dem_vs_lammps.sh [STEPS_2D] [STEPS_3D]      (defaults 100000 and 20000)
#
# Needs build/bench/dem_bench (bash scripts/setup.sh; VIBROHEAP_DEM_BENCH names another build's, e.g.
# one configured with -DVIBROHEAP_NATIVE=OFF) and LAMMPS (installed if missing). The heaps are the
# settled reference heaps of bench/heaps/ (bench/heaps/README.md). vibroheap runs with two threads
# exactly (--fixed-team), as LAMMPS runs two ranks.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
steps2d="${1:-100000}"
steps3d="${2:-20000}"
source "$root/bench/dem_common.sh"
need_lammps
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mpi=(mpirun --allow-run-as-root -np 2 --bind-to core)

$py "$root/bench/lammps/dump_to_data.py" "$root/bench/heaps/heap2d_hh_s4711.dump.gz" 80 "$work/heap2d.data"
$py "$root/bench/lammps/dump_to_data.py" "$root/bench/heaps/heap3d_hh_np1.dump.gz" 25 "$work/heap3d.data"

lammps_rate() { $py "$root/bench/lammps/lammps_rate.py" "$1"; }  # LOG -> particle-steps/s
ours() {  # ARGS... -> prints the run's line on stderr, its particle-steps/s on stdout
  local line
  line=$("$bench" "$@" | head -1)
  echo "$line" >&2
  sed -n 's/.*, \([0-9.e+]*\) particle-steps\/s.*/\1/p' <<< "$line"
}

row() {  # name ours1 ours2 lmp1 lmp2
  $py - "$@" <<'PY'
import sys
name, o1, o2, l1, l2 = sys.argv[1], *map(float, sys.argv[2:])
print(f"{name:4s} {o1:10.3g} {l1:10.3g} {o1 / l1:7.2f} | {o2:10.3g} {l2:10.3g} {o2 / l2:7.2f} | {o2 / o1:6.2f}")
PY
}

compare() {  # DIM STEPS -> one table row; both codes on heap<DIM>d, 1 and 2 cores
  local dim=$1 steps=$2 o1 o2 l1 l2
  o1=$(ours "heap${dim}d.data" --steps "$steps" --threads 1)
  o2=$(ours "heap${dim}d.data" --steps "$steps" --threads 2 --fixed-team)
  lmp -in "$root/bench/lammps/in.vib_data" -var data "heap${dim}d.data" -var dim "$dim" -var nrun "$steps" -log "l${dim}d1.log" > /dev/null
  "${mpi[@]}" lmp -in "$root/bench/lammps/in.vib_data" -var data "heap${dim}d.data" -var dim "$dim" -var nrun "$steps" -log "l${dim}d2.log" > /dev/null
  l1=$(lammps_rate "l${dim}d1.log")
  l2=$(lammps_rate "l${dim}d2.log")
  echo "LAMMPS ${dim}D: $l1 (1 rank), $l2 (2 ranks) particle-steps/s" >&2
  row "${dim}D" "$o1" "$o2" "$l1" "$l2"
}

cd "$work"
echo "== 2D: heap2d_hh_s4711 (3531 grains + 160 base), $steps2d steps, dt = 1/(640 f)"
r2d="$(compare 2 "$steps2d")"
echo "== 3D: heap3d_hh_np1 (15415 grains + 1961 base), $steps3d steps"
r3d="$(compare 3 "$steps3d")"

echo
echo "particle-steps/s      1 core: vibroheap   LAMMPS   ratio | 2 cores: vibroheap   LAMMPS   ratio | ours 2/1"
echo "$r2d"
echo "$r3d"
