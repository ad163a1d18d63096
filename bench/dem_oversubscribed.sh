#!/usr/bin/env bash
# vibroheap's DEM next to another CPU-bound process (issue 18): the 2D and 3D reference heaps
# vibrated with 1 thread and with 2, on an idle machine and with a busy loop that this script pins
# to the last core. `--threads 2` is what `vibroheap run` does (the thread team of thread_team.hpp
# chooses 1 or 2 from the timings); `--fixed-team` is two threads whatever happens (the engine
# before the team, and what LAMMPS's ranks do).
#
#   bash bench/dem_oversubscribed.sh [REPEATS] [STEPS_2D] [STEPS_3D]     (defaults 3, 20000, 2000)
#
# Prints the stepping loop's wall time of each run and, per repeat, the loaded 2-thread run's time
# over the loaded 1-thread run's (issue 18 asks for at most 1.3).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
repeats="${1:-3}"
steps2d="${2:-20000}"
steps3d="${3:-2000}"
source "$root/bench/dem_common.sh"
work="$(mktemp -d)"
busy=""
trap '[ -n "$busy" ] && kill "$busy" 2>/dev/null; rm -rf "$work"' EXIT
last_core=$(( $(nproc) - 1 ))
$py "$root/bench/lammps/dump_to_data.py" "$root/bench/heaps/heap2d_hh_s4711.dump.gz" 80 "$work/heap2d.data"
$py "$root/bench/lammps/dump_to_data.py" "$root/bench/heaps/heap3d_hh_np1.dump.gz" 25 "$work/heap3d.data"

loop() {  # ARGS... -> the run's line on stderr, its loop seconds on stdout
  local line
  line=$("$bench" "$@" | head -1)
  echo "  $line" >&2
  sed -n 's/.*, loop \([0-9.]*\) s,.*/\1/p' <<< "$line"
}
start_load() { taskset -c "$last_core" sh -c 'while :; do :; done' & busy=$!; sleep 0.5; }
stop_load() { kill "$busy"; wait "$busy" 2>/dev/null || true; busy=""; }

echo "heap repeat | idle: 1 thread  2 threads | loaded: 1 thread  2 threads  2 fixed | loaded 2/1  fixed 2/1"
for r in $(seq 1 "$repeats"); do
  for heap in "2d $steps2d" "3d $steps3d"; do
    read -r dim steps <<< "$heap"
    data="$work/heap$dim.data"
    echo "== heap$dim, $steps steps, repeat $r" >&2
    i1=$(loop "$data" --steps "$steps" --threads 1)
    i2=$(loop "$data" --steps "$steps" --threads 2)
    start_load
    b1=$(loop "$data" --steps "$steps" --threads 1)
    b2=$(loop "$data" --steps "$steps" --threads 2)
    bf=$(loop "$data" --steps "$steps" --threads 2 --fixed-team)
    stop_load
    $py -c "import sys; d, r, i1, i2, b1, b2, bf = sys.argv[1], sys.argv[2], *map(float, sys.argv[3:])
print(f'{d:4s} {r:6s} | {i1:13.2f} {i2:10.2f} | {b1:15.2f} {b2:10.2f} {bf:8.2f} | {b2 / b1:10.2f} {bf / b1:10.2f}')" \
      "$dim" "$r" "$i1" "$i2" "$b1" "$b2" "$bf"
  done
done
