// DEM engine invariants (ecosystem.md §3 T14, T16, T21, T24/T25, T29): momentum in a closed
// system, the static weight on the base, a grain on a vibrated base, thread invariance, history
// across neighbour rebuilds, and the pre-run and per-step checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include <cmath>
#include <numbers>
#include <random>

#include "dem_test_support.hpp"
#include "vibroheap/app/plugins.hpp"
#include "vibroheap/core/error.hpp"
#include "vibroheap/core/registry.hpp"
#include "vibroheap/dem/drive.hpp"

namespace vibroheap::dem {
namespace {

using testing::at;
using testing::settings;
using testing::thesis_law;

// A cloud of touching, spinning grains far from anything: no external force or torque.
TEST(DemConservation, MomentumInAClosedSystem) {
  const ContactKernel<LinearSpringDashpot> kernel(thesis_law());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1), size(0.5 / std::sqrt(2.0), 0.5);
  Grains<2> g;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) g.add_free(at<2>(0.9 * i, 0.9 * j), size(rng), {{u(rng), u(rng)}});
  for (auto& w : g.omega) w = 5 * u(rng);
  DemSimulation<2> sim(std::move(g), kernel, settings(1e-3, 0.0));
  auto angular = [&] {
    double l = 0;
    const auto& s = sim.grains();
    for (std::size_t k = 0; k < s.size(); ++k)
      l += cross(s.position[k], s.velocity[k]) / s.inv_mass[k] + s.omega[k] / s.inv_inertia[k];
    return l;
  };
  const Vec<2> p0 = sim.momentum();
  const double l0 = angular();
  double scale = 0;
  for (std::size_t k = 0; k < sim.grains().size(); ++k) scale += norm(sim.grains().velocity[k]) / sim.grains().inv_mass[k];
  sim.run(20000);
  EXPECT_LT(norm(sim.momentum() - p0), 1e-13 * scale);
  // The thesis's lever arm d_i/2 (4.7), not the contact point r_i − δ/2, leaves a torque of order
  // δ|f_t| per contact: angular momentum is conserved to the overlap, not to round-off.
  EXPECT_LT(std::abs(angular() - l0), 1e-3 * scale * 8);
}

// A settled column presses on the base with exactly its weight (T16).
TEST(DemStatics, SettledColumnWeighsOnTheBase) {
  const ContactKernel<LinearSpringDashpot> kernel(thesis_law());
  Grains<2> g;
  g.add_prescribed(at<2>(0, 0), 0.5, 0);
  double y = 0.5, weight = 0;
  for (int k = 0; k < 8; ++k) {
    const double r = 0.5 - 0.018 * k;
    y += r + 0.05;
    g.add_free(at<2>(0, y), r);
    y += r;
    weight += grain_mass<2>(r);
  }
  DemSimulation<2> sim(std::move(g), kernel, settings(2e-3));
  sim.run(150000);
  EXPECT_LT(sim.kinetic_energy(), 1e-12);
  EXPECT_NEAR(-sim.base_force()[1] / weight, 1.0, 1e-6);
}

// A nearly inelastic grain on a sinusoidally vibrated base grain (T21): for Γ < 1 it never leaves;
// for Γ > 1 it lifts off where the plate's deceleration first exceeds g, sin φ = 1/Γ.
double first_lift_off_phase(double gamma) {
  const Registry registry = make_registry();
  const DemUnits units;
  const double f = 200, w = 2 * std::numbers::pi * f;
  const double amplitude_mm = gamma * kLabGravity / (w * w) * 1e3;
  const auto excitation = testing::make_plugin<Excitation>(
      registry, PluginKind::kExcitation,
      "type = \"sinusoidal\"\namplitude = " + std::to_string(amplitude_mm) + "\nfrequency = 200\nramp_time = 0\n");
  // e ≈ 0.01 and stiff, so the contact force follows m(g + z̈) closely.
  const double k = 1e6, zeta = 0.826;
  const ContactKernel<LinearSpringDashpot> kernel(LinearSpringDashpot{k, k * 2 / 7, 2 * zeta * std::sqrt(k), 0.8});
  Grains<2> g;
  g.add_prescribed(at<2>(0, 0), 0.5, 0);
  const double v_base = amplitude_mm * 1e-3 * w / units.velocity();
  g.add_free(at<2>(0, 1 - 1.0 / k), 0.5, {{0, v_base}});
  DemSimulation<2> sim(std::move(g), kernel, settings(2e-5), excitation_drive(*excitation, units, 0.0));
  const double period = 1 / (f * units.time());
  while (sim.time() < 5 * period) {
    sim.step();
    if (sim.base_force()[1] >= 0) {
      const double phase = std::fmod(sim.time() / period, 1.0) * 2 * std::numbers::pi;
      return phase;
    }
  }
  return -1;  // never left the plate
}

TEST(DemVibratedBase, NoLiftOffBelowGammaOne) {
  EXPECT_EQ(first_lift_off_phase(0.8), -1);
  EXPECT_EQ(first_lift_off_phase(0.98), -1);
}

TEST(DemVibratedBase, LiftOffPhaseIsArcsinOfOneOverGamma) {
  const DemUnits units;
  const double w = 2 * std::numbers::pi * 200 * units.time();  // [1/√(d/g)]
  const double tolerance = w * 2e-3;  // ω · t_col of the stiff contact, 0.018 rad
  for (double gamma : {1.5, 2.0, 6.0}) EXPECT_NEAR(first_lift_off_phase(gamma), std::asin(1 / gamma), tolerance) << "Γ = " << gamma;
}

// A small 2D heap on a vibrated base, for the determinism tests: a triangle 40 grains wide on a
// base of 2 base_half_width + 1 grains.
DemSimulation<2> small_heap(const ContactLaw& law, const Excitation& excitation, int threads, std::int64_t resort_every = 0,
                            double skin = 0.3, int base_half_width = 20) {
  std::mt19937_64 rng(4711);
  std::uniform_real_distribution<double> size(0.5 / std::sqrt(2.0), 0.5);
  Grains<2> g;
  for (int i = -base_half_width; i <= base_half_width; ++i) g.add_prescribed(at<2>(i, 0), 0.5, i + base_half_width);
  for (int row = 0; row < 30; ++row)
    for (int col = 0; col < 40 - row; ++col) g.add_free(at<2>(-19.5 + col + 0.5 * row, 1.05 + 0.9 * row), size(rng));
  DemSettings s = settings(1e-3);
  s.threads = threads;
  s.outflow_level = -3;
  s.adapt_team = false;        // these threads,
  s.balance_on_speed = false;  // and the same borders on a loaded machine: the owed-force path below is reached
  s.resort_every_builds = resort_every;
  s.resort_min_grains = 0;
  s.skin = skin;
  const DemUnits units;
  return DemSimulation<2>(std::move(g), law, s, excitation_drive(excitation, units, excitation.start_time()));
}

TEST(DemDeterminism, OneTwoAndThreeThreadsAreBitwiseEqual) {
  const Registry registry = make_registry();
  const auto excitation = testing::make_plugin<Excitation>(registry, PluginKind::kExcitation, "type = \"sinusoidal\"\n");
  const ContactKernel<LinearSpringDashpot> kernel(thesis_law());
  auto one = small_heap(kernel, *excitation, 1);
  auto two = small_heap(kernel, *excitation, 2);
  auto three = small_heap(kernel, *excitation, 3);
  auto again = small_heap(kernel, *excitation, 1);
  for (auto* sim : {&one, &two, &three, &again}) sim->run(6000);
  ASSERT_GT(one.contacts().builds, 3);
  // The grains are stacked row by row, so each thread's range borders the next: pairs across the
  // border go through the lists of owed forces, which this test must exercise (how many cross at
  // the last step depends on the trajectory: 9 in one build of the engine, more in others).
  EXPECT_GT(two.contacts().threads[0].owed.size(), 0u);
  EXPECT_GT(three.contacts().threads[1].owed.size(), 0u);
  // So must the grains moved only after an earlier thread's loop.
  EXPECT_GT(two.contacts().threads[1].reached.size(), 0u);
  for (const auto* other : {&two, &three, &again}) {
    ASSERT_EQ(one.grains().size(), other->grains().size());
    EXPECT_TRUE(one.grains().position == other->grains().position);
    EXPECT_TRUE(one.grains().velocity == other->grains().velocity);
    EXPECT_TRUE(one.grains().omega == other->grains().omega);
    EXPECT_TRUE(one.contacts().history == other->contacts().history);
    EXPECT_EQ(one.base_force(), other->base_force());
  }
}

// Grains dropped on a square base in 3D from a jittered lattice: collisions, rebuilds and spins.
DemSimulation<3> small_drop_3d(const ContactLaw& law, const Excitation& excitation, int threads) {
  std::mt19937_64 rng(4711);
  std::uniform_real_distribution<double> size(0.35, 0.5), jitter(-0.05, 0.05);
  Grains<3> g;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) g.add_prescribed(at<3>(i, 0, j), 0.5, 10 * i + j);
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j)
      for (int k = 0; k < 6; ++k) g.add_free(at<3>(1 + 1.1 * i + jitter(rng), 1.2 + 1.1 * k, 1 + 1.1 * j + jitter(rng)), size(rng));
  DemSettings s = settings(1e-3);
  s.threads = threads;
  s.outflow_level = -3;
  s.adapt_team = false;
  s.balance_on_speed = false;
  const DemUnits units;
  return DemSimulation<3>(std::move(g), law, s, excitation_drive(excitation, units, excitation.start_time()));
}

// run(n) leaves each step's closing half-kick to the next step's first pass over the grains; it
// must give the bits of n single steps, however the steps are split into runs, and call its
// after_step once a step with the base force of that step.
template <int D>
void expect_runs_give_the_bits_of_single_steps(DemSimulation<D> stepped, DemSimulation<D> in_runs, std::int64_t steps) {
  std::vector<double> stepped_force, run_force;
  for (std::int64_t k = 0; k < steps; ++k) {
    stepped.step();
    stepped_force.push_back(stepped.base_force()[D - 1]);
  }
  const std::int64_t lengths[] = {1, 2, 7, 100, 1000, 3};
  for (std::size_t r = 0; in_runs.step_count() < steps; ++r)
    in_runs.run(std::min(lengths[r % 6], steps - in_runs.step_count()), [&] { run_force.push_back(in_runs.base_force()[D - 1]); });
  ASSERT_GT(stepped.contacts().builds, 3);
  EXPECT_EQ(stepped.contacts().builds, in_runs.contacts().builds);
  EXPECT_TRUE(stepped_force == run_force) << D << "D";
  EXPECT_TRUE(stepped.grains().position == in_runs.grains().position) << D << "D";
  EXPECT_TRUE(stepped.grains().velocity == in_runs.grains().velocity) << D << "D";
  EXPECT_TRUE(stepped.grains().omega == in_runs.grains().omega) << D << "D";
  EXPECT_TRUE(stepped.contacts().history == in_runs.contacts().history) << D << "D";
}

TEST(DemDeterminism, RunsGiveTheBitsOfSingleSteps) {
  const Registry registry = make_registry();
  const auto excitation = testing::make_plugin<Excitation>(registry, PluginKind::kExcitation, "type = \"sinusoidal\"\n");
  const ContactKernel<LinearSpringDashpot> kernel(thesis_law());
  for (int threads : {1, 2}) {
    expect_runs_give_the_bits_of_single_steps(small_heap(kernel, *excitation, threads), small_heap(kernel, *excitation, threads), 3000);
    expect_runs_give_the_bits_of_single_steps(small_drop_3d(kernel, *excitation, threads), small_drop_3d(kernel, *excitation, threads), 3000);
  }
}

// A team that changes size between steps (ThreadTeam tries one thread fewer or more every few
// tenths of a second) ends one parallel region and starts another, which closes the last step's
// kick in its first pass: the run must keep the bits of a one-thread run. The changes follow the
// machine's timing; the heap (2000 free grains, two threads' worth) runs until the team has run
// steps with both sizes, and the bits are compared whatever happened.
TEST(DemDeterminism, ATeamThatChangesSizeMidRunKeepsTheBits) {
  const Registry registry = make_registry();
  const auto excitation = testing::make_plugin<Excitation>(registry, PluginKind::kExcitation, "type = \"sinusoidal\"\n");
  const ContactKernel<LinearSpringDashpot> kernel(thesis_law());
  auto wide_heap = [&](int threads, bool adapt) {
    std::mt19937_64 rng(4711);
    std::uniform_real_distribution<double> size(0.5 / std::sqrt(2.0), 0.5);
    Grains<2> g;
    for (int i = -36; i <= 36; ++i) g.add_prescribed(at<2>(i, 0), 0.5, i + 36);
    for (int row = 0; row < 40; ++row)
      for (int col = 0; col < 70 - row; ++col) g.add_free(at<2>(-34.5 + col + 0.5 * row, 1.05 + 0.9 * row), size(rng));
    DemSettings s = settings(1e-3);
    s.threads = threads;
    s.outflow_level = -3;
    s.adapt_team = adapt;
    return DemSimulation<2>(std::move(g), kernel, s, excitation_drive(*excitation, DemUnits{}, excitation->start_time()));
  };
  auto adapting = wide_heap(2, true);
  ASSERT_GE(adapting.grains().free_count(), 2 * ThreadTeam::kGrainsPerThread);
  auto both_sizes_ran = [&] { return adapting.team().particle_steps()[0] > 0 && adapting.team().particle_steps()[1] > 0; };
  while (adapting.step_count() < 200000 && !(both_sizes_ran() && adapting.step_count() >= 3000)) adapting.run(1000);
  auto one = wide_heap(1, false);
  one.run(adapting.step_count());
  EXPECT_TRUE(one.grains().position == adapting.grains().position);
  EXPECT_TRUE(one.grains().velocity == adapting.grains().velocity);
  EXPECT_TRUE(one.grains().omega == adapting.grains().omega);
  EXPECT_TRUE(one.contacts().history == adapting.contacts().history);
  EXPECT_EQ(one.base_force(), adapting.base_force());
  if (!both_sizes_ran()) GTEST_SKIP() << "the team kept one size for " << adapting.step_count() << " steps: the change of team was not reached";
}

// An overlap that grows too deep during a run stops it at the step where it happened, as single
// steps do, with one thread or two; so does an exception from after_step, which is not called again.
TEST(DemChecks, ADeepOverlapDuringARunStopsItAtItsStep) {
  const ContactKernel<LinearSpringDashpot> kernel(thesis_law());
  auto collision = [&](int threads) {
    Grains<2> g;
    g.add_free(at<2>(0, 0), 0.5, {}, 17);
    g.add_free(at<2>(0, 1.5), 0.5, {{0, -40}}, 42);  // far too fast for k_n = 1e4: 0.2 radii exceeded
    DemSettings s = settings(1e-4, 0.0);
    s.threads = threads;
    s.adapt_team = false;
    return DemSimulation<2>(std::move(g), kernel, s);
  };
  auto message = [](auto&& advance) {
    try {
      advance();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  auto stepped = collision(1);
  const std::string expected = message([&] {
    for (int k = 0; k < 1000; ++k) stepped.step();
  });
  ASSERT_NE(expected.find("grains 17 and 42 overlap by"), std::string::npos) << expected;
  for (int threads : {1, 2}) {
    auto in_run = collision(threads);
    EXPECT_EQ(message([&] { in_run.run(1000); }), expected) << threads << " threads";
  }
  auto callback = collision(2);
  int calls = 0;
  EXPECT_EQ(message([&] {
              callback.run(10, [&] {
                if (++calls == 3) throw Error(ErrorCategory::kRuntime, "after_step stops");
              });
            }),
            "after_step stops");
  EXPECT_EQ(calls, 3);
}

// A build lists, for each grain i, exactly the grains j > i within r_i + r_j + skin (no pair of
// two base grains), each once: checked against all pairs of a polydisperse cloud on a base, in
// 2D and 3D, in a cloud sparse enough for empty cells and dense enough for full ones, in random
// order and in the grid's order (where the search passes over the cells before a grain's own).
template <int D>
void expect_list_is_every_pair_within_the_skin(bool in_cell_order) {
  std::mt19937_64 rng(D);
  std::uniform_real_distribution<double> u(0, 1), size(0.25, 0.5);
  Grains<D> g;
  for (int k = 0; k < 12; ++k) {
    Vec<D> x;
    x[0] = 0.9 * k;
    g.add_prescribed(x, 0.5, k);
  }
  const int n = D == 2 ? 400 : 1500;
  for (int k = 0; k < n; ++k) {
    Vec<D> x;
    for (int a = 0; a < D; ++a) x[a] = (a == D - 1 ? 6.0 : 10.0) * u(rng) * (k % 5 == 0 ? 2 : 1);
    g.add_free(x, size(rng));
  }
  ContactList<D> c;
  c.skin = 0.3;
  if (in_cell_order) g.sort_spatially(neighbour_cell(g, c.skin));
  c.build(g);
  std::size_t listed = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    std::vector<std::uint32_t> expected, found(c.partner.begin() + c.first[i], c.partner.begin() + c.first[i + 1]);
    for (std::size_t j = std::max(i + 1, i < g.prescribed ? g.prescribed : 0); j < g.size(); ++j) {
      const double reach = g.radius[i] + g.radius[j] + c.skin;
      if (norm2(g.position[i] - g.position[j]) < reach * reach) expected.push_back(static_cast<std::uint32_t>(j));
    }
    std::sort(found.begin(), found.end());
    ASSERT_EQ(found, expected) << "grain " << i << " in " << D << "D";
    listed += found.size();
  }
  EXPECT_GT(listed, static_cast<std::size_t>(n));
}

TEST(DemNeighbours, TheListHoldsEveryPairWithinTheSkinOnce) {
  for (bool in_cell_order : {false, true}) {
    expect_list_is_every_pair_within_the_skin<2>(in_cell_order);
    expect_list_is_every_pair_within_the_skin<3>(in_cell_order);
  }
}

// The list is rebuilt only when the two largest displacements since the last build (measured
// from the base's own) add up to the skin; grains that leave are dropped from it without a build
// (ContactList::drop_grains): at every step, every pair that touches, found by testing all pairs,
// must be in the list.
TEST(DemNeighbours, NoTouchingPairIsMissingFromTheList) {
  const Registry registry = make_registry();
  const auto excitation = testing::make_plugin<Excitation>(registry, PluginKind::kExcitation, "type = \"sinusoidal\"\n");
  const ContactKernel<LinearSpringDashpot> kernel(thesis_law());
  // The small heap's triangle on half its base: its flanks slide off the edges and are removed.
  auto sim = small_heap(kernel, *excitation, 1, 0, 0.3, 10);
  std::size_t checked = 0, removed_seen = 0, dropped_without_build = 0;
  for (int k = 0; k < 4000; ++k) {
    const std::int64_t builds = sim.contacts().builds, removed = sim.clock().removed;
    sim.step();
    dropped_without_build += sim.clock().removed > removed && sim.contacts().builds == builds;
    const Grains<2>& g = sim.grains();
    const ContactList<2>& c = sim.contacts();
    for (std::size_t i = 0; i < g.size(); ++i)
      for (std::size_t j = std::max(i + 1, i < g.prescribed ? g.prescribed : 0); j < g.size(); ++j) {
        const double reach = g.radius[i] + g.radius[j];
        if (norm2(g.position[i] - g.position[j]) >= reach * reach) continue;
        ++checked;
        bool listed = false;
        for (std::uint32_t p = c.first[i]; p < c.first[i + 1]; ++p) listed = listed || c.partner[p] == j;
        ASSERT_TRUE(listed) << "grains " << g.id[i] << " and " << g.id[j] << " touch at step " << k << " but are not listed";
      }
    removed_seen = static_cast<std::size_t>(sim.clock().removed);
  }
  EXPECT_GT(checked, 100000u);
  EXPECT_GT(removed_seen, 0u);  // grains left
  EXPECT_GT(dropped_without_build, 0u);  // and the list went on without them
}

// One grain flying at another at rest: a pair missing from the list can touch only once its two
// grains have together moved by the skin, so with the other at rest the flying one travels the
// whole skin between builds (LAMMPS's check, half the skin for each grain, rebuilds twice as
// often), and the collision is the one a list rebuilt at every step gives, to the bit.
TEST(DemNeighbours, AGrainFlyingAtOneAtRestTravelsTheWholeSkinBetweenBuilds) {
  const ContactKernel<LinearSpringDashpot> kernel(thesis_law());
  const double gap = 5;  // [d] between the surfaces, closed at speed 1
  auto fly = [&](double skin) {
    Grains<2> g;
    g.add_free(at<2>(0, 0), 0.5, {}, 0);
    g.add_free(at<2>(1 + gap, 0), 0.5, {{-1, 0}}, 1);
    DemSettings s = settings(1e-3, 0.0);
    s.skin = skin;
    DemSimulation<2> sim(std::move(g), kernel, s);
    sim.run(4990);  // the surfaces meet at t = 5
    const std::int64_t builds_before_contact = sim.contacts().builds;
    sim.run(1000);  // the contact lasts t_col = 0.03: long over
    return std::pair{sim, builds_before_contact};
  };
  const auto [coarse, coarse_builds] = fly(0.3);
  const auto [every_step, every_step_builds] = fly(1e-9);
  EXPECT_LT(coarse.grains().velocity[0][0], -0.3);  // they did collide
  EXPECT_TRUE(coarse.grains().velocity == every_step.grains().velocity);
  EXPECT_TRUE(coarse.grains().position == every_step.grains().position);
  EXPECT_GT(every_step_builds, 4900);
  EXPECT_LE(coarse_builds, static_cast<std::int64_t>(gap / 0.3) + 1);  // LAMMPS's check: gap / 0.15
}

// A grain resting on a plate vibrated at Γ < 1 moves with it, by 2A = 2 d at 20 Hz, but not
// relative to it: displacements are measured from the base's own, so the plate's motion alone
// never rebuilds the list (LAMMPS's check rebuilds it at every 0.15 d of the plate's travel).
TEST(DemNeighbours, AGrainRidingThePlateNeedsNoRebuild) {
  const Registry registry = make_registry();
  const DemUnits units;
  const double f = 20, w = 2 * std::numbers::pi * f, gamma = 0.8;
  const double amplitude_mm = gamma * kLabGravity / (w * w) * 1e3;
  const auto excitation = testing::make_plugin<Excitation>(
      registry, PluginKind::kExcitation,
      "type = \"sinusoidal\"\namplitude = " + std::to_string(amplitude_mm) + "\nfrequency = 20\nramp_time = 0\n");
  const ContactKernel<LinearSpringDashpot> kernel(thesis_law());
  Grains<2> g;
  g.add_prescribed(at<2>(0, 0), 0.5, 0);
  const double v_base = amplitude_mm * 1e-3 * w / units.velocity();
  g.add_free(at<2>(0, 1 - 1e-4), 0.5, {{0, v_base}});  // compressed by its weight, m g/k
  DemSimulation<2> sim(std::move(g), kernel, settings(1e-3), excitation_drive(*excitation, units, 0.0));
  const double period = 1 / (f * units.time());
  double lowest = sim.grains().position[1][1], highest = lowest;
  while (sim.time() < 2 * period) {
    sim.step();
    lowest = std::min(lowest, sim.grains().position[1][1]);
    highest = std::max(highest, sim.grains().position[1][1]);
  }
  EXPECT_GT(highest - lowest, 1.9);            // it rode the plate up and down by 2A
  EXPECT_LT(sim.base_force()[1], 0.0);         // still pressing on it: F_b = −m(g + z̈)
  EXPECT_EQ(sim.contacts().builds, 1);         // the first build only
}

// Issue 18: large heaps are put back in cell order at every few neighbour builds, so grains move
// in memory and their contact histories must move with them, also when a pair's order flips
// (u_ji = −u_ij). Compared over a few steps, before round-off (a different summation order) is
// amplified by the collisions: a lost history would change the tangential forces by ~k_t u.
TEST(DemOrder, ResortedGrainsKeepTheirContactHistories) {
  const Registry registry = make_registry();
  const auto excitation = testing::make_plugin<Excitation>(registry, PluginKind::kExcitation, "type = \"sinusoidal\"\n");
  const ContactKernel<LinearSpringDashpot> kernel(thesis_law());
  auto heap = small_heap(kernel, *excitation, 1);
  heap.run(6000);
  Grains<2> reversed = heap.grains();
  // Reverse the free grains, so that every pair's order flips.
  std::vector<std::int64_t> order(reversed.size());
  for (std::size_t k = 0; k < order.size(); ++k)
    order[k] = static_cast<std::int64_t>(k < reversed.prescribed ? k : reversed.size() - 1 - (k - reversed.prescribed));
  reversed.reorder(order);
  ContactList<2> contacts = heap.contacts();
  contacts.build(reversed, &order);
  ASSERT_GT(heap.contacts().touching(), 100u);
  EXPECT_EQ(contacts.touching(), heap.contacts().touching());
  // Pair histories by grain ids, oriented from the lower id.
  auto histories = [](const Grains<2>& g, const ContactList<2>& c) {
    std::map<std::pair<std::int64_t, std::int64_t>, Vec<2>> by_ids;
    for (std::size_t i = 0; i + 1 < c.first.size(); ++i)
      for (std::uint32_t p = c.first[i]; p < c.first[i + 1]; ++p)
        if (c.in_contact[p]) {
          const std::int64_t a = g.id[i], b = g.id[c.partner[p]];
          by_ids[{std::min(a, b), std::max(a, b)}] = a < b ? c.history[p] : -c.history[p];
        }
    return by_ids;
  };
  EXPECT_EQ(histories(heap.grains(), heap.contacts()), histories(reversed, contacts));

  DemSettings s = settings(1e-3);
  s.outflow_level = -3;
  const DemUnits units;
  DemSimulation<2> a(heap.grains(), heap.contacts(), kernel, s, excitation_drive(*excitation, units, excitation->start_time()), heap.clock());
  DemSimulation<2> b(reversed, contacts, kernel, s, excitation_drive(*excitation, units, excitation->start_time()), heap.clock());
  a.run(20);
  b.run(20);
  std::map<std::int64_t, std::size_t> where;
  for (std::size_t k = 0; k < a.grains().size(); ++k) where[a.grains().id[k]] = k;
  double worst = 0;
  for (std::size_t k = 0; k < b.grains().size(); ++k)
    worst = std::max(worst, norm(b.grains().velocity[k] - a.grains().velocity[where.at(b.grains().id[k])]));
  EXPECT_LT(worst, 1e-12);
}

TEST(DemOrder, ResortingRunsAreBitwiseTheSameForAnyNumberOfThreads) {
  const Registry registry = make_registry();
  const auto excitation = testing::make_plugin<Excitation>(registry, PluginKind::kExcitation, "type = \"sinusoidal\"\n");
  const ContactKernel<LinearSpringDashpot> kernel(thesis_law());
  // A thin skin and a re-sort at every second build: many re-sorts in a short run.
  auto one = small_heap(kernel, *excitation, 1, 2, 0.01);
  auto two = small_heap(kernel, *excitation, 2, 2, 0.01);
  auto three = small_heap(kernel, *excitation, 3, 2, 0.01);
  for (auto* sim : {&one, &two, &three}) sim->run(3000);
  ASSERT_GT(one.contacts().builds, 10);
  std::vector<std::int64_t> ids(one.grains().id.begin() + static_cast<std::ptrdiff_t>(one.grains().prescribed), one.grains().id.end());
  EXPECT_FALSE(std::is_sorted(ids.begin(), ids.end()));  // the order did change
  // Sorted along x, each thread's range is a slab standing on its own part of the base: the base
  // rows are shared out, and their forces reach partners of either thread.
  for (const auto* sim : {&two, &three}) {
    const auto& base_first = sim->contacts().base_first;
    EXPECT_GT(base_first[1], 0u);
    EXPECT_LT(base_first[1], sim->grains().prescribed);
  }
  for (const auto* other : {&two, &three}) {
    EXPECT_TRUE(one.grains().id == other->grains().id);
    EXPECT_TRUE(one.grains().position == other->grains().position);
    EXPECT_TRUE(one.contacts().history == other->contacts().history);
  }
}

// A block resting on a slope gentler than μ: the tangential spring holds
// it, and rebuilding the neighbour list at every tiny displacement must not reset the spring.
TEST(DemHistory, StickingContactSurvivesNeighbourRebuilds) {
  const ContactKernel<LinearSpringDashpot> kernel(thesis_law());
  auto rest_on_slope = [&](double skin) {
    const double big = 1e3, r = 0.5, slope = std::atan(0.5);
    Grains<2> g;
    g.add_prescribed(at<2>(0, 0), big, 0);
    g.add_free(at<2>((big + r) * std::sin(slope), (big + r - 1e-4) * std::cos(slope)), r, {}, 1);
    g.inv_inertia[1] = 0;  // a block: a free ball would roll down any slope
    DemSettings s = settings(1e-3);
    s.skin = skin;
    DemSimulation<2> sim(std::move(g), kernel, s);
    const Vec<2> start = sim.grains().position[1];
    sim.run(20000);
    return std::pair{norm(sim.grains().position[1] - start), sim.contacts().builds};
  };
  const auto [coarse, coarse_builds] = rest_on_slope(0.3);
  const auto [fine, fine_builds] = rest_on_slope(2e-6);
  EXPECT_GT(fine_builds, 20);
  EXPECT_LT(coarse, 2e-3);
  EXPECT_NEAR(fine, coarse, 1e-9);
}

// A free grain of the smallest and one of the largest diameter the fill draws, on a base grain.
Grains<2> smallest_and_largest_on_a_base() {
  Grains<2> g;
  g.add_prescribed(at<2>(0, 0), 0.5, 0);
  g.add_free(at<2>(0, 1.2), 0.5 / std::sqrt(2.0));
  g.add_free(at<2>(2, 1.2), 0.5);
  return g;
}

TEST(DemChecks, TooLargeTimeStepIsRefusedWithBothNumbers) {
  const ContactKernel<LinearSpringDashpot> kernel(thesis_law());
  const Grains<2> g = smallest_and_largest_on_a_base();
  const double t_col = std::numbers::pi / std::sqrt(1e4 / 0.25 - std::pow(10 / 0.5, 2));  // two d = 1/√2 grains
  try {
    check_time_step(g, kernel, 1e-3, 20, "dt", false);
    FAIL() << "dt = 1e-3 > t_col/20 must be refused";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kPhysics);
    const std::string text = e.what();
    EXPECT_NE(text.find("t_col/20 = 0.000789"), std::string::npos) << text;
    EXPECT_NE(text.find("two free grains of d = 0.707"), std::string::npos) << text;
    EXPECT_NE(text.find("allow_large_timestep"), std::string::npos) << text;
  }
  EXPECT_NEAR(time_step_collision(g, kernel).collision_time, t_col, 1e-12);
  EXPECT_NO_THROW(check_time_step(g, kernel, 1e-3, 20, "dt", true));
  EXPECT_NO_THROW(check_time_step(g, kernel, 7e-4, 20, "dt", false));
}

TEST(DemChecks, TheThesisTimeStepPairIsTwoGrainsOfTheLargestDiameter) {
  // (4.11) with the thesis's unit mass m: t_col = π/√(2k/m − η²/m²) = 0.02227 √(d/g), and (4.10)
  // gives e = exp(−η t_col/m) = 0.80 (table 4.1), whatever smaller grains are present.
  const ContactKernel<LinearSpringDashpot> kernel(thesis_law());
  const Grains<2> g = smallest_and_largest_on_a_base();
  const CollisionTimeCheck c = time_step_collision(g, kernel, TimeStepPair::kLargestGrains);
  const double t_col = std::numbers::pi / std::sqrt(2 * 1e4 - 10.0 * 10.0);
  EXPECT_NEAR(c.collision_time, t_col, 1e-12);
  EXPECT_NEAR(c.collision_time, 0.02227, 1e-5);
  EXPECT_NEAR(std::exp(-10 * c.collision_time), 0.800, 5e-4);
  EXPECT_NE(c.pair.find("two grains of the largest d = 1"), std::string::npos) << c.pair;
  // The shortest collision of the same grains is two d = 1/√2 grains: √2 faster and a little more.
  EXPECT_NEAR(c.collision_time / time_step_collision(g, kernel).collision_time, 1.4107, 1e-3);
  // 1e-3 is within t_col/20 of the largest pair but not of the smallest.
  EXPECT_NO_THROW(check_time_step(g, kernel, 1e-3, 20, "dt", false, TimeStepPair::kLargestGrains));
  EXPECT_THROW(check_time_step(g, kernel, 1e-3, 20, "dt", false), Error);
}

TEST(DemChecks, DeepOverlapStopsTheRunNamingTheGrains) {
  const ContactKernel<LinearSpringDashpot> kernel(thesis_law());
  Grains<2> g;
  g.add_free(at<2>(0, 0), 0.5, {}, 17);
  g.add_free(at<2>(0, 0.6), 0.5, {}, 42);
  try {
    DemSimulation<2> sim(std::move(g), kernel, settings(1e-4, 0.0));
    FAIL() << "an overlap of 0.8 radii must stop the run";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kRuntime);
    EXPECT_NE(std::string(e.what()).find("grains 17 and 42 overlap by 0.8"), std::string::npos) << e.what();
  }
}

TEST(DemChecks, NonFiniteStateStopsTheRunNamingTheGrain) {
  const ContactKernel<LinearSpringDashpot> kernel(thesis_law());
  Grains<2> g;
  g.add_free(at<2>(0, 0), 0.5, {}, 3);
  g.add_free(at<2>(5, 0), 0.5, {{NAN, 0}}, 9);
  DemSimulation<2> sim(std::move(g), kernel, settings(1e-4));
  try {
    sim.run(10);
    FAIL() << "a NaN velocity must stop the run";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kRuntime);
    EXPECT_NE(std::string(e.what()).find("grain 9 has a non-finite position at step 1"), std::string::npos) << e.what();
  }
}

TEST(DemRegistry, ContactLawsAreChosenByName) {
  const Registry registry = make_registry();
  for (const char* name : {"linear_spring_dashpot", "hertz_mindlin"}) {
    const auto law = testing::make_plugin<ContactLaw>(registry, PluginKind::kContactLaw, "type = \"" + std::string(name) + "\"\n");
    EXPECT_GT(law->collision_time(0.5, 0.25), 0);
  }
  const auto thesis = testing::make_plugin<ContactLaw>(registry, PluginKind::kContactLaw, "type = \"linear_spring_dashpot\"\n");
  EXPECT_NEAR(thesis->restitution(0.5, 0.25), 0.8003, 1e-4);
  EXPECT_NEAR(thesis->collision_time(0.5, 0.25), 0.022270, 1e-6);
}

}  // namespace
}  // namespace vibroheap::dem
