#!/usr/bin/env bash
# Sweeps: what running points as separate processes costs (issue 14).
#   bash bench/sweep_overhead.sh            (after bash scripts/setup.sh)
# 1. Per-point overhead: an 8-point sweep of a study that does almost nothing (excitation_trace
#    over 1 ms), one job, no figures: each point's wall time is process start, validation and
#    writing run.h5; the sweep's own time per point adds the parent's bookkeeping.
# 2. --jobs 2 on 8 short points (studies/continuum_sweep with its figures): the time the points
#    took to run against the sum of their own wall times / 2, both from the same run (the sweep's
#    last progress line), and the whole command's time.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/vibroheap
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
point_walls() { /usr/bin/python3 -c "
import json, glob, sys
w = [json.load(open(f))['wall_time'] for f in sorted(glob.glob(sys.argv[1] + '/points/*/point.json'))]
print(len(w), sum(w), max(w))" "$1"; }

start=$(date +%s.%N)
$bin run studies/excitation_trace/study.toml --out "$out/trace" --sweep excitation.amplitude=0.01,0.02,0.03,0.04,0.05,0.06,0.07,0.08 \
  --set start_time=0 --set end_time=0.001 --jobs 1 --no-plot -q >/dev/null
end=$(date +%s.%N)
read -r n sum max < <(point_walls "$out/trace")
echo "per-point overhead: $n points, mean point wall $(echo "$sum / $n" | bc -l | cut -c1-6) s (max $(echo "$max" | cut -c1-6) s), sweep $(echo "($end - $start) / $n" | bc -l | cut -c1-6) s per point"

for jobs in 1 2; do
  start=$(date +%s.%N)
  $bin run studies/continuum_sweep/study.toml --out "$out/c$jobs" --jobs "$jobs" >/dev/null 2>"$out/c$jobs.err"
  end=$(date +%s.%N)
  # "sweep: 8 points ran in T s, J at a time; their own wall times add up to S s"
  read -r ran sum < <(sed -n 's/^sweep: [0-9]* points ran in \([0-9.]*\) s, [0-9]* at a time; their own wall times add up to \([0-9.]*\) s$/\1 \2/p' "$out/c$jobs.err")
  total=$(echo "$end - $start" | bc -l)
  echo "continuum_sweep --jobs $jobs: points ran in $ran s (sum of point walls $sum s): ratio $(echo "$ran / ($sum / $jobs)" | bc -l | cut -c1-5);" \
       "whole command $(echo "$total" | cut -c1-6) s with validation, collect and the ensemble figures"
done
