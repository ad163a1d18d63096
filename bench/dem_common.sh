# Sourced by the DEM benches (root set by the caller): the peer, installed when missing, and our
# bench program (VIBROHEAP_DEM_BENCH names another build's, e.g. one with -DVIBROHEAP_NATIVE=OFF).
need_lammps() {
  command -v lmp >/dev/null && return
  echo "installing the peer: apt-get install -y lammps openmpi-bin" >&2
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq lammps openmpi-bin >&2 ||
    { echo "LAMMPS not found and could not be installed (apt-get install lammps openmpi-bin)" >&2; exit 2; }
}
bench="${VIBROHEAP_DEM_BENCH:-$root/build/bench/dem_bench}"
[ -x "$bench" ] || { echo "$bench missing: bash scripts/setup.sh" >&2; exit 2; }
py=/usr/bin/python3
