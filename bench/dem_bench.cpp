// Times vibroheap's DEM on a heap settled by LAMMPS, vibrated with the thesis's drive, the way
// ../shared/bench/lammps/in.vib2d runs it: same dt (one period = 640 steps), same skin (0.3 d),
// rebuild when a grain moved half the skin, grains removed below y (z) = −3 d.
//
//   dem_bench DUMP [--steps N] [--threads T] [--base-radius R] [--law linear_spring_dashpot|hertz_mindlin]
//
// Prints particle-steps per second: the sum over steps of the grain count (base included, as
// LAMMPS counts atoms) divided by the wall time of the stepping loop.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "vibroheap/app/plugins.hpp"
#include "vibroheap/config/study_file.hpp"
#include "vibroheap/core/error.hpp"
#include "vibroheap/dem/drive.hpp"
#include "vibroheap/dem/lammps_dump.hpp"

using namespace vibroheap;
using namespace vibroheap::dem;

template <class Interface>
std::unique_ptr<Interface> make(const Registry& registry, PluginKind kind, const std::string& toml) {
  Diagnostics problems;
  const ParameterSet p = resolve_plugin(parse_study_text(toml, "dem_bench").root, kind, "plugin", registry, problems);
  if (!problems.empty()) throw ConfigError(problems);
  return registry.create<Interface>(p, 1);
}

template <int D>
int run(const DumpSnapshot& dump, long steps, int threads, double base_radius, const std::string& law_name) {
  const Registry registry = make_registry();
  const auto law = make<ContactLaw>(registry, PluginKind::kContactLaw, "type = \"" + law_name + "\"\n");
  const auto shaker = make<Excitation>(registry, PluginKind::kExcitation,
                                       "type = \"sinusoidal\"\namplitude = 0.04\nfrequency = 200\nramp_time = 0.25\n");
  const DemUnits units;
  Grains<D> g;
  std::int64_t id = 1000000;
  if constexpr (D == 2) {
    for (double x = -base_radius + 0.5; x < base_radius; x += 1.0) g.add_prescribed(Vec<2>{{x, 0.0}}, 0.5, id++);
  } else {
    const int n = static_cast<int>(std::floor(base_radius));
    for (int i = -n; i <= n; ++i)
      for (int j = -n; j <= n; ++j)
        if (i * i + j * j <= base_radius * base_radius) g.add_prescribed(Vec<3>{{double(i), double(j), 0.0}}, 0.5, id++);
  }
  add_free_grains(dump, g);
  g.sort_spatially(2.3);
  DemSettings s;
  s.dt = 1.0 / (640 * 200 * units.time());
  s.skin = 0.3;
  s.threads = threads;
  s.outflow_level = -3;
  DemSimulation<D> sim(std::move(g), *law, s, excitation_drive(*shaker, units, shaker->start_time()));
  const std::size_t n0 = sim.grains().size();
  double particle_steps = 0;
  const auto start = std::chrono::steady_clock::now();
  for (long k = 0; k < steps; ++k) {
    sim.step();
    particle_steps += static_cast<double>(sim.grains().size());
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double n = static_cast<double>(sim.grains().size());
  std::printf("vibroheap %dD %s threads=%d: grains %zu -> %zu, steps %ld, loop %.2f s, rebuilds %lld, pairs/grain %.2f, "
              "contacts/grain %.2f, %.3g particle-steps/s\n",
              D, law_name.c_str(), threads, n0, sim.grains().size(), steps, seconds,
              static_cast<long long>(sim.contacts().builds), sim.contacts().pairs() / n, sim.contacts().touching() / n,
              particle_steps / seconds);
  return 0;
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: dem_bench DUMP [--steps N] [--threads T] [--base-radius R] [--law NAME]\n");
    return 2;
  }
  long steps = 100000;
  int threads = 1;
  double base_radius = -1;
  std::string law = "linear_spring_dashpot";
  for (int a = 2; a + 1 < argc; a += 2) {
    if (!std::strcmp(argv[a], "--steps")) steps = std::stol(argv[a + 1]);
    else if (!std::strcmp(argv[a], "--threads")) threads = std::stoi(argv[a + 1]);
    else if (!std::strcmp(argv[a], "--base-radius")) base_radius = std::stod(argv[a + 1]);
    else if (!std::strcmp(argv[a], "--law")) law = argv[a + 1];
    else {
      std::fprintf(stderr, "dem_bench: unknown option '%s'\n", argv[a]);
      return 2;
    }
  }
  try {
    const DumpSnapshot dump = read_lammps_dump(argv[1]);
    if (dump.dimension == 2) return run<2>(dump, steps, threads, base_radius > 0 ? base_radius : 80, law);
    return run<3>(dump, steps, threads, base_radius > 0 ? base_radius : 25, law);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 4;
  }
}
