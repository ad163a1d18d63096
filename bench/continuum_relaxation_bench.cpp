// The fig 3.7 relaxation (R = 40 mm, dr = 0.5 mm, NDT c = 0.068, μ = 0.45, A = 0.04 mm,
// f = 200 Hz, h − h_R ∝ R^1.6 − r^1.6, h(0) = 10 mm, h_R = 1 mm) to t = 5 s with the thesis's
// explicit scheme (dt = 1e-5 s) and with vibroheap's implicit TR-BDF2, side by side: wall times,
// their ratio, and each scheme's L∞ distance from a converged reference (the implicit scheme at
// rtol = 1e-11 on the same grid) at the saved times.
//   build/bench/continuum_relaxation_bench [implicit rtol, default 1e-6]

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "ndt.hpp"
#include "sinusoidal.hpp"
#include "vibroheap/continuum/solver.hpp"

using namespace vibroheap;

namespace {

const std::vector<double> kTimes{0.26, 0.5, 1, 2, 3, 5};

struct Result {
  std::vector<std::vector<double>> profiles;
  double seconds = 0;
  ContinuumStats stats;
};

Result run(ContinuumSetup setup, int repeats) {
  const Sinusoidal plate(0.04e-3, 200.0, 0.0, 9.8);
  const TransportOperator<Ndt> ndt(Ndt{0.068, 0.45}, 1e-3);
  Result best;
  best.seconds = 1e300;
  for (int k = 0; k < repeats; ++k) {
    Result r;
    const auto start = std::chrono::steady_clock::now();
    ContinuumSolver solver(setup, ndt, plate);
    std::vector<double> h(solver.centres().size());
    for (std::size_t i = 0; i < h.size(); ++i) h[i] = 1e-3 + 9e-3 * (1 - std::pow(solver.centres()[i] / 0.04, 1.6));
    double t = 0;
    for (double t_out : kTimes) {
      solver.advance(h, t, t_out);
      r.profiles.push_back(h);
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.stats = solver.stats();
    if (r.seconds < best.seconds) best = r;
  }
  return best;
}

double linf(const Result& a, const Result& b) {
  double worst = 0;
  for (std::size_t k = 0; k < a.profiles.size(); ++k)
    for (std::size_t i = 0; i < a.profiles[k].size(); ++i)
      worst = std::max(worst, std::abs(a.profiles[k][i] - b.profiles[k][i]));
  return worst;
}

}  // namespace

int main(int argc, char** argv) {
  ContinuumSetup setup;
  setup.radius = 0.04;
  setup.cells = 80;
  setup.edge_height = 1e-3;
  const double h0 = 10e-3;

  ContinuumSetup reference = setup;
  reference.rtol = 1e-11;
  reference.atol = 1e-15;
  const Result ref = run(reference, 1);

  ContinuumSetup explicit_setup = setup;
  explicit_setup.scheme = TimeScheme::kExplicit;
  explicit_setup.explicit_dt = 1e-5;
  const Result ex = run(explicit_setup, 3);

  ContinuumSetup implicit_setup = setup;
  implicit_setup.rtol = argc > 1 ? std::atof(argv[1]) : 1e-6;
  implicit_setup.atol = 1e-9;
  const Result im = run(implicit_setup, 50);

  std::printf("fig 3.7 case, N = 80, t = 0 → 5 s, L∞ over t = 0.26, 0.5, 1, 2, 3, 5 s vs reference (rtol 1e-11, %ld steps)\n",
              ref.stats.steps);
  std::printf("  explicit (thesis), dt = 1e-5 s   : %8.4f s  %7ld steps               L∞ = %.2e m = %.1e h(0)\n",
              ex.seconds, ex.stats.steps, linf(ex, ref), linf(ex, ref) / h0);
  std::printf("  implicit TR-BDF2, rtol = %.0e  : %8.4f s  %7ld steps (%ld rejected) L∞ = %.2e m = %.1e h(0)\n",
              implicit_setup.rtol, im.seconds, im.stats.steps, im.stats.rejected, linf(im, ref), linf(im, ref) / h0);
  std::printf("  speed-up explicit/implicit: %.0f×   (requirement: ≥ 100× with L∞ < 1e-3 h(0) for both)\n",
              ex.seconds / im.seconds);
  const bool ok = linf(im, ref) < 1e-3 * h0 && linf(ex, ref) < 1e-3 * h0;
  if (!ok) std::printf("  accuracy requirement NOT met\n");
  return ok ? 0 : 1;
}
