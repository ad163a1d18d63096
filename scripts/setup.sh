#!/usr/bin/env bash
# Sets up vibroheap on Debian 12: installs the Debian packages it needs (only those missing, quietly),
# then configures and builds it (Release unless BUILD_TYPE says otherwise) into build/.
#   bash scripts/setup.sh            # extra CMake arguments: VIBROHEAP_CMAKE_ARGS="-DVIBROHEAP_WERROR=ON"
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake git pkg-config
  libeigen3-dev libboost-dev libhdf5-dev hdf5-tools libceres-dev libtoml11-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev
  python3 python3-numpy python3-scipy python3-matplotlib python3-h5py python3-pandas
  python3-dev pybind11-dev python3-pytest python3-nbclient python3-ipykernel
  lammps openmpi-bin zlib1g-dev libnetcdf-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null | grep -qx installed || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

build_type=${BUILD_TYPE:-Release}
# shellcheck disable=SC2086
cmake -S . -B build -DCMAKE_BUILD_TYPE="$build_type" ${VIBROHEAP_CMAKE_ARGS:-} >/dev/null
if ! cmake --build build -j"$(nproc)" >build/build.log 2>&1; then
  grep -Ev '^\[ *[0-9]+%\]' build/build.log | tail -n 60 >&2
  echo "setup: build failed (full log: build/build.log)" >&2
  exit 1
fi
echo "setup: built build/vibroheap ($build_type)" >&2
