#!/usr/bin/env bash
# A longer fuzz run than CI's (tests/fuzz/fuzz.py; CI runs 2500 cases with seed 1):
#   bash bench/fuzz.sh [CASES] [SEED]        e.g. bash bench/fuzz.sh 50000 7
# Needs a build (bash scripts/setup.sh). Prints each finding and the summary; the cases of a failed
# run stay in the printed work folder.
set -euo pipefail
cd "$(dirname "$0")/.."
cases=${1:-20000}
seed=${2:-$RANDOM}
work=$(mktemp -d /tmp/vibroheap_fuzz_XXXXXX)
echo "fuzz: $cases cases, seed $seed, work folder $work" >&2
if /usr/bin/python3 tests/fuzz/fuzz.py --binary build/vibroheap --runner build/tests/fuzz_runner \
     --cases "$cases" --seed "$seed" --work "$work"; then
  rm -rf "$work"
else
  echo "fuzz: findings above; cases kept in $work" >&2
  exit 1
fi
