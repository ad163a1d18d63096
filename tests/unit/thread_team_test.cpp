// Issue 18: the DEM's team of threads follows the machine. A run asked for two threads on a core
// shared with another process must not be slower than one thread (the barriers of a step wait for
// a descheduled thread); the choice is made from timings alone, so it is tested here with
// synthetic step times: the cost per particle-step of each team size is what the test says.
#include <gtest/gtest.h>

#include <functional>

#include "vibroheap/dem/thread_team.hpp"

namespace {

using vibroheap::dem::ThreadTeam;

// Runs `steps` steps of `grains` grains, each taking cost(team size, wall time so far) seconds per
// particle-step; returns the wall time.
double drive(ThreadTeam& team, int steps, std::size_t grains, const std::function<double(int, double)>& cost) {
  double wall = 0;
  for (int k = 0; k < steps; ++k) {
    const double seconds = cost(team.size(), wall) * static_cast<double>(grains);
    team.record(seconds, grains);
    wall += seconds;
  }
  return wall;
}

constexpr std::size_t kGrains = 4000;
constexpr double kOne = 60e-9;  // s per particle-step of one thread: 0.24 ms a step

TEST(ThreadTeam, KeepsTwoThreadsWhileTheyAreFaster) {
  ThreadTeam team(2, true, kGrains, 2.0);
  ASSERT_EQ(team.size(), 2);
  drive(team, 100000, kGrains, [](int n, double) { return n == 2 ? 0.65 * kOne : kOne; });  // 24 s
  EXPECT_EQ(team.size(), 2);
  EXPECT_EQ(team.mostly(), 2);
  EXPECT_EQ(team.note(), "");
  // The tries of one thread cost a few per cent of the run.
  EXPECT_GT(team.particle_steps()[1], 0.95 * (team.particle_steps()[0] + team.particle_steps()[1]));
}

TEST(ThreadTeam, FallsBackToOneThreadWhenTwoWaitForABusyCore) {
  // Measured on the 2D heap with a busy loop on one of two cores: two threads 1.7x slower than one.
  ThreadTeam team(2, true, kGrains, 2.0);
  const int steps = 100000;
  const double wall = drive(team, steps, kGrains, [](int n, double) { return n == 2 ? 1.7 * kOne : kOne; });
  EXPECT_EQ(team.size(), 1);
  EXPECT_EQ(team.note(), "2 threads ran 0.59x as fast as 1 (a core busy with another process, or too few grains)");
  const double one_thread = steps * kGrains * kOne;
  EXPECT_LT(wall, 1.1 * one_thread);  // issue 18 asks for at most 1.3x
}

TEST(ThreadTeam, ReturnsToTwoThreadsWhenTheCoreIsFreeAgain) {
  ThreadTeam team(2, true, kGrains, 2.0);
  // A competing process runs for the first 10 s of wall time.
  auto cost = [](int n, double wall) { return n == 2 ? (wall < 10 ? 1.7 : 0.65) * kOne : kOne; };
  drive(team, 40000, kGrains, cost);  // ~10 s
  EXPECT_EQ(team.size(), 1);
  drive(team, 40000, kGrains, [&](int n, double) { return cost(n, 20); });
  EXPECT_EQ(team.size(), 2);
  EXPECT_EQ(team.note(), "");
}

TEST(ThreadTeam, ReactsToALoadThatStartsDuringTheRun) {
  ThreadTeam team(2, true, kGrains, 2.0);
  drive(team, 200000, kGrains, [](int n, double) { return n == 2 ? 0.65 * kOne : kOne; });  // ~30 s, the tries spaced out
  ASSERT_EQ(team.size(), 2);
  // The slowdown itself starts a try, without waiting for the next scheduled one.
  double wall = 0;
  int steps = 0;
  while (team.size() == 2 && steps < 100000) {
    wall += 1.7 * kOne * kGrains;
    team.record(1.7 * kOne * kGrains, kGrains);
    ++steps;
  }
  EXPECT_EQ(team.size(), 1);
  EXPECT_LT(wall, 0.5);  // a few windows of 0.1 s, not the 6.4 s between scheduled tries
}

TEST(ThreadTeam, StartsFromTheFreeCoresAndTheHeapSize) {
  const ThreadTeam busy(2, true, kGrains, 1.0);
  EXPECT_EQ(busy.size(), 1);
  EXPECT_EQ(busy.note(), "1.0 of " + std::to_string(vibroheap::usable_cores()) + " cores idle at the start");
  const ThreadTeam small(4, true, 1500, 4.0);
  EXPECT_EQ(small.size(), 1);
  EXPECT_EQ(small.note(), "1500 grains give each of 4 threads too little work");
  ThreadTeam fixed(3, false, 100, 0.0);
  EXPECT_EQ(fixed.size(), 3);
  drive(fixed, 20000, 100, [](int n, double) { return n * kOne; });
  EXPECT_EQ(fixed.size(), 3);
  EXPECT_EQ(fixed.note(), "");
}

}  // namespace
