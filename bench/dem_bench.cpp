// Times vibroheap's DEM on a heap from a LAMMPS data file (bench/lammps/dump_to_data.py: free
// grains type 1, base grains type 2; the same file LAMMPS reads), vibrated with the thesis's drive
// the way ../shared/bench/lammps/in.vib2d runs it: same dt (one period = 640 steps), same skin
// (0.3 d), grains removed below y (z) = −3 d. The rebuild rule is vibroheap's own (docs/dem.md: the two
// largest displacements against the skin; LAMMPS's deck rebuilds when one grain moved half of it).
//
//   dem_bench DATA [--steps N] [--threads T] [--fixed-team] [--shuffle] [--law linear_spring_dashpot|hertz_mindlin]
//   dem_bench DATA --builds K [--shuffle]
//
// --threads T is the most threads, as in `vibroheap run`: the engine runs fewer while they are
// faster (thread_team.hpp). --fixed-team runs exactly T (what a speed-up is measured with).
// --shuffle puts the free grains in random memory order instead of cell order.
//
// Prints particle-steps per second: the sum over steps of the grain count (base included, as
// LAMMPS counts atoms) divided by the wall time of the stepping loop, and the peak resident memory.
// --builds K times the neighbour-list build alone instead, K times on the settled heap by one
// thread (the pair search and the history carried over): nanoseconds per grain per build, the
// fastest and the median of the K, since a loaded machine can only make a build slower.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <sys/resource.h>

#include "vibroheap/app/plugins.hpp"
#include "vibroheap/config/study_file.hpp"
#include "vibroheap/core/error.hpp"
#include "vibroheap/dem/drive.hpp"
#include "vibroheap/dem/simulation.hpp"

using namespace vibroheap;
using namespace vibroheap::dem;

template <class Interface>
std::unique_ptr<Interface> make(const Registry& registry, PluginKind kind, const std::string& toml) {
  Diagnostics problems;
  const ParameterSet p = resolve_plugin(parse_study_text(toml, "dem_bench").root, kind, "plugin", registry, problems);
  if (!problems.empty()) throw ConfigError(problems);
  return registry.create<Interface>(p, 1);
}

// The atoms of a LAMMPS data file in atom_style sphere (id type diameter density x y z).
struct DataAtoms {
  std::vector<std::array<double, 3>> x;
  std::vector<double> radius;
  std::vector<int> type;
  std::vector<std::int64_t> id;
  int dimension = 2;
};

DataAtoms read_data_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorCategory::kIo, "cannot open " + path);
  DataAtoms a;
  std::string line;
  bool atoms = false;
  while (std::getline(in, line)) {
    if (line.rfind("Atoms", 0) == 0) {
      atoms = true;
      std::getline(in, line);  // the blank line after the header
      continue;
    }
    if (!atoms) continue;
    if (line.empty()) break;
    std::istringstream f(line);
    std::int64_t id;
    int type;
    double diameter, density, x, y, z;
    if (!(f >> id >> type >> diameter >> density >> x >> y >> z)) throw Error(ErrorCategory::kIo, path + ": bad atom line: " + line);
    a.id.push_back(id);
    a.type.push_back(type);
    a.radius.push_back(0.5 * diameter);
    a.x.push_back({x, y, z});
    if (z != 0) a.dimension = 3;
  }
  if (a.id.empty()) throw Error(ErrorCategory::kIo, path + ": no Atoms section");
  return a;
}

// The LAMMPS decks' skin [d], which the drive's runs and the build timings use alike.
constexpr double kSkin = 0.3;

template <int D>
int time_builds(Grains<D> g, long builds) {
  ContactList<D> c;
  c.skin = kSkin;
  c.build(g);
  std::vector<double> ns;
  for (long k = 0; k < builds; ++k) {
    const auto start = std::chrono::steady_clock::now();
    c.build(g);
    ns.push_back(std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count() / static_cast<double>(g.size()));
  }
  std::sort(ns.begin(), ns.end());
  std::printf("vibroheap %dD neighbour build: grains %zu, pairs/grain %.2f, builds %ld, %.0f ns per grain (fastest), %.0f (median)\n", D,
              g.size(), c.pairs() / static_cast<double>(g.size()), builds, ns.front(), ns[ns.size() / 2]);
  return 0;
}

template <int D>
int run(const DataAtoms& atoms, long steps, long builds, int threads, bool fixed_team, bool shuffle, const std::string& law_name) {
  const Registry registry = make_registry();
  const auto law = make<ContactLaw>(registry, PluginKind::kContactLaw, "type = \"" + law_name + "\"\n");
  const auto shaker = make<Excitation>(registry, PluginKind::kExcitation,
                                       "type = \"sinusoidal\"\namplitude = 0.04\nfrequency = 200\nramp_time = 0.25\n");
  const DemUnits units;
  Grains<D> g;
  auto at = [&](std::size_t k) {
    Vec<D> x;
    for (int a = 0; a < D; ++a) x[a] = atoms.x[k][a];
    return x;
  };
  for (std::size_t k = 0; k < atoms.id.size(); ++k)
    if (atoms.type[k] == 2) g.add_prescribed(at(k), atoms.radius[k], atoms.id[k]);
  for (std::size_t k = 0; k < atoms.id.size(); ++k)
    if (atoms.type[k] != 2) g.add_free(at(k), atoms.radius[k], {}, atoms.id[k]);
  if (shuffle) {
    // The memory order of a heap that has flowed for long without re-sorting: what the order
    // kept by Grains::sort_spatially saves.
    std::vector<std::int64_t> order(g.size());
    std::iota(order.begin(), order.end(), std::int64_t{0});
    std::mt19937_64 rng(4711);
    std::shuffle(order.begin() + static_cast<std::ptrdiff_t>(g.prescribed), order.end(), rng);
    g.reorder(order);
  } else {
    g.sort_spatially(neighbour_cell(g, kSkin));
  }
  if (builds > 0) return time_builds(std::move(g), builds);
  DemSettings s;
  s.dt = 1.0 / (640 * 200 * units.time());
  s.skin = kSkin;
  s.threads = threads;
  s.adapt_team = !fixed_team;
  s.outflow_level = -3;
  DemSimulation<D> sim(std::move(g), *law, s, excitation_drive(*shaker, units, shaker->start_time()));
  const std::size_t n0 = sim.grains().size();
  double particle_steps = 0;
  const double build_seconds_before = sim.contacts().build_seconds;  // the constructor's build is not in the loop
  const auto start = std::chrono::steady_clock::now();
  sim.run(steps, [&] { particle_steps += static_cast<double>(sim.grains().size()); });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double n = static_cast<double>(sim.grains().size());
  std::string used;
  const std::vector<double>& by_team = sim.team().particle_steps();
  for (std::size_t t = 0; t < by_team.size(); ++t)
    if (by_team[t] > 0) used += (used.empty() ? "" : ", ") + std::to_string(t + 1) + ": " + std::to_string(std::lround(100 * by_team[t] / particle_steps)) + " %";
  std::printf("vibroheap %dD %s threads=%d%s (steps by team size %s): grains %zu -> %zu, steps %ld, loop %.2f s, rebuilds %lld, "
              "pairs/grain %.2f, contacts/grain %.2f, %.3g particle-steps/s, %.1f %% of the loop in builds\n",
              D, law_name.c_str(), threads, fixed_team ? " fixed" : "", used.c_str(), n0, sim.grains().size(), steps, seconds,
              static_cast<long long>(sim.contacts().builds), sim.contacts().pairs() / n, sim.contacts().touching() / n,
              particle_steps / seconds, 100 * (sim.contacts().build_seconds - build_seconds_before) / seconds);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("peak RSS %.1f MB, %.0f bytes per grain\n", usage.ru_maxrss / 1024.0, usage.ru_maxrss * 1024.0 / static_cast<double>(n0));
  return 0;
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: dem_bench DATA [--steps N] [--threads T] [--fixed-team] [--shuffle] [--law NAME]\n"
                         "       dem_bench DATA --builds K [--shuffle]\n");
    return 2;
  }
  long steps = 100000, builds = 0;
  int threads = 1;
  std::string law = "linear_spring_dashpot";
  bool fixed_team = false, shuffle = false;
  for (int a = 2; a < argc; a += 2) {
    if (!std::strcmp(argv[a], "--fixed-team")) {
      fixed_team = true;
      --a;  // a flag: no value follows
    } else if (!std::strcmp(argv[a], "--shuffle")) {
      shuffle = true;
      --a;
    } else if (a + 1 >= argc) {
      std::fprintf(stderr, "dem_bench: '%s' needs a value\n", argv[a]);
      return 2;
    } else if (!std::strcmp(argv[a], "--steps")) steps = std::stol(argv[a + 1]);
    else if (!std::strcmp(argv[a], "--builds")) builds = std::stol(argv[a + 1]);
    else if (!std::strcmp(argv[a], "--threads")) threads = std::stoi(argv[a + 1]);
    else if (!std::strcmp(argv[a], "--law")) law = argv[a + 1];
    else {
      std::fprintf(stderr, "dem_bench: unknown option '%s'\n", argv[a]);
      return 2;
    }
  }
  try {
    const DataAtoms atoms = read_data_file(argv[1]);
    return atoms.dimension == 2 ? run<2>(atoms, steps, builds, threads, fixed_team, shuffle, law)
                                : run<3>(atoms, steps, builds, threads, fixed_team, shuffle, law);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 4;
  }
}
