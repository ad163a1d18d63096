// Fitting c of the NDT law (μ fixed) to 10⁴ noisy (S, v̄) points with vibroheap's Ceres model and
// with scipy's curve_fit, side by side: wall times (best of 7), their ratio, and the estimates.
//   build/bench/fit_bench [points, default 10000]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

#include "vibroheap/app/plugins.hpp"
#include "vibroheap/config/study_file.hpp"
#include "vibroheap/fitting/fitting_model.hpp"

using namespace vibroheap;

int main(int argc, char** argv) {
  const std::size_t n = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 10000;
  const double v = 0.04e-3 * 2 * M_PI * 200, c = 0.068, mu = 0.45;
  std::mt19937_64 rng(2018);
  std::uniform_real_distribution<double> slope(0.01, 0.4);
  std::normal_distribution<double> noise(0.0, 2e-4);
  DataTable table;
  const auto csv = std::filesystem::temp_directory_path() / ("vibroheap_fit_bench_" + std::to_string(::getpid()) + ".csv");
  std::ofstream out(csv);
  out.precision(17);
  for (std::size_t i = 0; i < n; ++i) {
    const double S = slope(rng), y = c * v / (mu * mu) * S / (1 - S * S / (mu * mu)) + noise(rng);
    table.columns["slope"].push_back(S);
    table.columns["mean_velocity"].push_back(y);
    out << S << "," << y << "\n";
  }
  out.close();

  const Registry registry = make_registry();
  const StudyFile f = parse_study_text("type = \"ndt\"\nefficiency = 0.05\n", "bench");
  Diagnostics d;
  const auto model = registry.create<FittingModel>(resolve_plugin(f.root, PluginKind::kFittingModel, "", registry, d), 1);
  // The best of 7 wall times of a model's fit of the table, and its result.
  auto timed = [&](const FittingModel& m, FitResult& result) {
    double fastest = 1e300;
    for (int k = 0; k < 7; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      result = m.fit(FitData{&table});
      fastest = std::min(fastest, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return fastest;
  };
  FitResult r;
  const double best = timed(*model, r);
  // The same fit through the generic law fit (fitting/law.cpp): the law's exact Jacobian (Jets), blocks of 256 points.
  const StudyFile g = parse_study_text("type = \"law\"\nfree = \"efficiency\"\nlaw = {type = \"ndt\", efficiency = 0.05, friction = 0.45}\n",
                                       "bench");
  const auto generic = registry.create<FittingModel>(resolve_plugin(g.root, PluginKind::kFittingModel, "", registry, d), 1);
  FitResult rg;
  const double best_generic = timed(*generic, rg);
  const std::string cmd = "/usr/bin/python3 '" VIBROHEAP_SOURCE_DIR "/bench/fit_scipy_peer.py' '" + csv.string() + "'";
  FILE* pipe = popen(cmd.c_str(), "r");
  double scipy_seconds = 0, scipy_c = 0, scipy_sigma = 0;
  const int got = pipe ? std::fscanf(pipe, "%lf %lf %lf", &scipy_seconds, &scipy_c, &scipy_sigma) : 0;
  if (pipe) pclose(pipe);
  std::filesystem::remove(csv);
  std::printf("NDT fit of c (μ = 0.45 fixed) to %zu points\n", n);
  std::printf("  vibroheap (Ceres)   : %8.2f ms  c = %.8f ± %.3g\n", best * 1e3, r.value[0], r.stddev[0]);
  std::printf("  vibroheap law fit   : %8.2f ms  c = %.8f ± %.3g   (generic/hand-written time %.2f)\n", best_generic * 1e3, rg.value[0],
              rg.stddev[0], best_generic / best);
  std::printf("  iterations: hand-written %d, law fit %d (both start c at its linear least-squares value)\n", r.iterations, rg.iterations);
  if (got != 3) {
    std::printf("  scipy curve_fit     : not run (needs /usr/bin/python3 with python3-scipy)\n");
    return 1;
  }
  std::printf("  scipy curve_fit     : %8.2f ms  c = %.8f ± %.3g\n", scipy_seconds * 1e3, scipy_c, scipy_sigma);
  std::printf("  time ratio scipy/vibroheap: %.2f   (estimates differ by %.1e relative)\n", scipy_seconds / best,
              std::abs(r.value[0] / scipy_c - 1));
  return 0;
}
