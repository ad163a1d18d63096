#!/usr/bin/env bash
# vibroheap's DEM against LAMMPS on 3D heaps of ~10^4, 10^5 and 10^6 grains (issue 18), 1 and 2
# cores, both codes on the same data file, one after the other, REPEATS times.
#
#   bash bench/dem_scaling.sh [REPEATS] [OUT]        (defaults 3 and runs/bench)
#   VIBROHEAP_SCALING_SIZES="1x1 500" bash bench/dem_scaling.sh 1 /tmp/s    (a quick look)
#
# The heaps: the settled 3D reference heap bench/heaps/heap3d_hh_np1.dump.gz (R = 25 d, 15415 grains
# on 1961 base grains) repeated side by side (bench/lammps/dump_to_data.py --tile): 1x1, 2x3 and
# 8x7 copies, 1.7e4, 1.0e5 and 9.7e5 grains, every grain in the settled neighbourhood of the
# reference heap. Each is vibrated for a fixed number of steps (the thesis's drive with its ramp,
# dt = 1/(640 f), skin 0.3 d, rebuild check every step): vibroheap with 1 thread and 2 threads
# (--fixed-team: the engine's own speed-up, without the team choice of thread_team.hpp), LAMMPS
# with 1 rank and `mpirun -np 2`; and two 1-thread vibroheap runs at once, whose summed rate over
# the 1-thread rate is what two cores of this machine give two independent copies of the work (the
# ceiling of any 2-core speed-up: shared caches, memory bandwidth, the host's scheduling). Prints
# particle-steps/s, the ratios and the peak resident memory per grain of the one-core runs
# (process peak RSS / grains, libraries included); writes OUT/dem_scaling.csv and OUT/dem_scaling.png.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
repeats="${1:-3}"
out="$(mkdir -p "${2:-$root/runs/bench}" && cd "${2:-$root/runs/bench}" && pwd)"
# Tiles and steps, ~1e8 particle-steps each; VIBROHEAP_SCALING_SIZES="1x1 500" for a quick look.
read -r -a flat <<< "${VIBROHEAP_SCALING_SIZES:-1x1 6000 2x3 1000 8x7 100}"
sizes=()
for ((k = 0; k + 1 < ${#flat[@]}; k += 2)); do sizes+=("${flat[k]} ${flat[k + 1]}"); done
source "$root/bench/dem_common.sh"
need_lammps
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mpi=(mpirun --allow-run-as-root -np 2 --bind-to core)
rss() { sed -n 's/^peak RSS \([0-9.]*\) MB$/\1/p' "$1"; }
rate() { sed -n 's/.*, \([0-9.e+]*\) particle-steps\/s.*/\1/p' "$1"; }

csv="$out/dem_scaling.csv"
echo "repeat,grains,steps,ours_1,lammps_1,ours_2,lammps_2,ours_rss_mb,lammps_rss_mb,copies_2" > "$csv"
for size in "${sizes[@]}"; do
  read -r tiles steps <<< "$size"
  data="$work/heap_$tiles.data"
  $py "$root/bench/lammps/dump_to_data.py" "$root/bench/heaps/heap3d_hh_np1.dump.gz" 25 "$data" --tile "$tiles"
  grains=$(sed -n 's/^\([0-9]*\) atoms$/\1/p' "$data")
  for r in $(seq 1 "$repeats"); do
    echo "== $grains grains ($tiles tiles), $steps steps, repeat $r of $repeats" >&2
    $py "$root/bench/lammps/peak_rss.py" "$bench" "$data" --steps "$steps" --threads 1 > "$work/o1" 2> "$work/o1.err"
    "$bench" "$data" --steps "$steps" --threads 2 --fixed-team > "$work/o2"
    "$bench" "$data" --steps "$steps" --threads 1 > "$work/c1" & copy=$!
    "$bench" "$data" --steps "$steps" --threads 1 > "$work/c2"
    wait "$copy"
    o1=$(rate "$work/o1")
    o2=$(rate "$work/o2")
    c2=$($py -c "import sys; print(float(sys.argv[1]) + float(sys.argv[2]))" "$(rate "$work/c1")" "$(rate "$work/c2")")
    (cd "$work" && $py "$root/bench/lammps/peak_rss.py" lmp -in "$root/bench/lammps/in.vib_data" -var data "$data" -var dim 3 \
       -var nrun "$steps" -log l1.log > /dev/null 2> l1.err)
    (cd "$work" && "${mpi[@]}" lmp -in "$root/bench/lammps/in.vib_data" -var data "$data" -var dim 3 -var nrun "$steps" -log l2.log > /dev/null)
    l1=$($py "$root/bench/lammps/lammps_rate.py" "$work/l1.log")
    l2=$($py "$root/bench/lammps/lammps_rate.py" "$work/l2.log")
    head -1 "$work/o1" >&2
    head -1 "$work/o2" >&2
    echo "LAMMPS: $l1 (1 rank), $l2 (2 ranks) particle-steps/s" >&2
    echo "two 1-thread runs at once: $c2 particle-steps/s together" >&2
    echo "$r,$grains,$steps,$o1,$l1,$o2,$l2,$(rss "$work/o1.err"),$(rss "$work/l1.err"),$c2" >> "$csv"
  done
done

$py - "$csv" "$out/dem_scaling.png" <<'PY'
import csv, sys
from collections import defaultdict
rows = list(csv.DictReader(open(sys.argv[1])))
by = defaultdict(list)
for r in rows:
    by[int(r['grains'])].append({k: float(v) for k, v in r.items()})
print("\n  grains  steps | 1 core: vibroheap     LAMMPS  ratio | 2 cores: vibroheap     LAMMPS  ratio | ours 2/1 | 2 copies/1 | bytes/grain: ours  LAMMPS")
for n, rr in sorted(by.items()):
    for r in rr:
        print(f"{n:8d} {int(r['steps']):6d} | {r['ours_1']:18.3g} {r['lammps_1']:10.3g} {r['ours_1'] / r['lammps_1']:6.2f} |"
              f" {r['ours_2']:18.3g} {r['lammps_2']:10.3g} {r['ours_2'] / r['lammps_2']:6.2f} | {r['ours_2'] / r['ours_1']:8.2f} |"
              f" {r['copies_2'] / r['ours_1']:10.2f} |"
              f" {r['ours_rss_mb'] * 2**20 / n:17.0f} {r['lammps_rss_mb'] * 2**20 / n:7.0f}")
try:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit(0)
fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
ns = sorted(by)
for key, label, style in [('ours_1', 'vibroheap, 1 thread', 'o-C0'), ('ours_2', 'vibroheap, 2 threads', 's-C0'),
                          ('lammps_1', 'LAMMPS, 1 rank', 'o--C3'), ('lammps_2', 'LAMMPS, 2 ranks', 's--C3')]:
    mean = [sum(r[key] for r in by[n]) / len(by[n]) for n in ns]
    low = [mean[k] - min(r[key] for r in by[n]) for k, n in enumerate(ns)]
    high = [max(r[key] for r in by[n]) - mean[k] for k, n in enumerate(ns)]
    ax.errorbar(ns, mean, yerr=[low, high], fmt=style, label=label, capsize=3)
ax.set_xscale('log'); ax.set_xlabel('grains N (3D heap, base included)'); ax.set_ylabel('particle-steps / s')
ax.set_ylim(bottom=0); ax.legend(); ax.set_title('throughput (mean, min–max of the repeats)')
for key, label, style in [('ours_rss_mb', 'vibroheap', 'o-C0'), ('lammps_rss_mb', 'LAMMPS', 'o--C3')]:
    bx.plot(ns, [sum(r[key] for r in by[n]) / len(by[n]) * 2**20 / n for n in ns], style, label=label)
bx.set_xscale('log'); bx.set_yscale('log'); bx.set_xlabel('grains N'); bx.set_ylabel('peak RSS / N  [bytes per grain]')
bx.legend(); bx.set_title('memory, one core')
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=120)
print(f"wrote {sys.argv[1]} and {sys.argv[2]}")
PY
