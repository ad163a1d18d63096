// What a DEM step's meeting points cost (framework/include/vibroheap/dem/team_barrier.hpp): an
// OpenMP parallel region opened and closed (it only stores a number), libgomp's barrier, and vibroheap's TeamBarrier, each
// repeated many times by two threads with nothing else to do.
//   build/bench/barrier_bench [repeats]      (default 200000)
#include <omp.h>

#include <cstdio>
#include <cstdlib>

#include "vibroheap/dem/team_barrier.hpp"

int main(int argc, char** argv) {
  const long n = argc > 1 ? std::atol(argv[1]) : 200000;
  if (n <= 0) {
    std::fprintf(stderr, "barrier_bench: repeats must be a positive count, not '%s'\n", argv[1]);
    return 2;
  }
  constexpr int kThreads = 2;
  long touched[kThreads] = {};  // the region's only work, printed so that it is not left out
  double t = omp_get_wtime();
  for (long i = 0; i < n; ++i) {
#pragma omp parallel num_threads(kThreads)
    touched[omp_get_thread_num()] = i;
  }
  const double region = (omp_get_wtime() - t) / static_cast<double>(n);
  t = omp_get_wtime();
#pragma omp parallel num_threads(kThreads)
  for (long i = 0; i < n; ++i) {
#pragma omp barrier
  }
  const double omp_barrier = (omp_get_wtime() - t) / static_cast<double>(n);
  vibroheap::dem::TeamBarrier barrier;
  t = omp_get_wtime();
#pragma omp parallel num_threads(kThreads)
  for (long i = 0; i < n; ++i) barrier.wait(omp_get_num_threads());
  const double team_barrier = (omp_get_wtime() - t) / static_cast<double>(n);
  std::printf("%d threads, %ld repeats: parallel region %.2f us, #pragma omp barrier %.2f us, TeamBarrier %.2f us (last repeat %ld)\n",
              kThreads, n, region * 1e6, omp_barrier * 1e6, team_barrier * 1e6, touched[kThreads - 1]);
}
