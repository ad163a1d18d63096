#!/usr/bin/env bash
# Sets up and builds vibroheap with warnings as errors, then runs the whole test suite.
#   bash scripts/test.sh [ctest arguments, e.g. -R Cli]
set -euo pipefail
cd "$(dirname "$0")/.."
VIBROHEAP_CMAKE_ARGS="${VIBROHEAP_CMAKE_ARGS:-} -DVIBROHEAP_WERROR=ON" bash scripts/setup.sh
ctest --test-dir build --output-on-failure -j"$(nproc)" "$@"
