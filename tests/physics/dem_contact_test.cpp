// DEM contact physics against closed-form results (ecosystem.md §3 T1, T2, T4, T5, T7, T8, T10, T19):
// free fall, restitution and collision time (4.10)–(4.11), Coulomb sliding, slip → roll, oblique
// impacts, Hertz impact and the time-step convergence order.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dem_test_support.hpp"
#include "vibroheap/app/plugins.hpp"

namespace vibroheap::dem {
namespace {

using testing::at;
using testing::collide;
using testing::settings;
using testing::thesis_law;

template <int D>
void check_free_fall() {
  const ContactKernel<LinearSpringDashpot> kernel(thesis_law());
  Grains<D> g;
  const double v0[] = {0.0, 5.0, -5.0};
  for (int k = 0; k < 3; ++k) g.add_free(at<D>(10.0 * k, 100.0), 0.5, vertical<D>(v0[k]));
  const double dt = 1e-3;
  DemSimulation<D> sim(std::move(g), kernel, settings(dt));
  sim.run(4000);
  const double t = sim.time();
  for (int k = 0; k < 3; ++k) {
    const double y = 100.0 + v0[k] * t - 0.5 * t * t, v = v0[k] - t;
    EXPECT_NEAR(sim.grains().position[k][D - 1], y, 1e-12 * std::abs(y));
    EXPECT_NEAR(sim.grains().velocity[k][D - 1], v, 1e-12 * std::max(1.0, std::abs(v)));
    EXPECT_EQ(sim.grains().position[k][0], 10.0 * k);
  }
}
TEST(DemFreeFall, VelocityVerletIsExactUnderGravity2D) { check_free_fall<2>(); }
TEST(DemFreeFall, VelocityVerletIsExactUnderGravity3D) { check_free_fall<3>(); }

// (4.10)–(4.11): against a fixed grain the effective mass is m; for two equal free grains it is m/2,
// which is the thesis's formula exactly.
TEST(DemRestitution, BounceOnFixedGrainMatchesLinearDashpotTheory) {
  const LinearSpringDashpot law = thesis_law();
  const double m = 1.0;
  const double t_col = std::numbers::pi / std::sqrt(law.normal_stiffness / m - std::pow(law.normal_damping / (2 * m), 2));
  const double e = std::exp(-law.normal_damping * t_col / (2 * m));
  for (double speed : {0.05, 0.5, 3.0}) {
    const auto hit = collide<2>(law, 0.5, 0.5, true, speed, 2000);
    EXPECT_NEAR(hit.duration / t_col, 1.0, 1e-3) << "v = " << speed;
    EXPECT_NEAR(hit.restitution / e, 1.0, 1e-3) << "v = " << speed;
  }
}

TEST(DemRestitution, TwoEqualGrainsGiveThesisValues) {
  const LinearSpringDashpot law = thesis_law();
  const double t_col = std::numbers::pi / std::sqrt(2e4 - 100.0);  // (4.11), m = 1
  const double e = std::exp(-10.0 * t_col);                        // (4.10), m = 1
  EXPECT_NEAR(e, 0.80, 0.01);  // table 4.1: e = 0.8
  for (double speed : {0.1, 1.0}) {
    const auto hit3 = collide<3>(law, 0.5, 0.5, false, speed, 2000);
    EXPECT_NEAR(hit3.duration / t_col, 1.0, 1e-3);
    EXPECT_NEAR(hit3.restitution / e, 1.0, 1e-3);
    EXPECT_LT(hit3.momentum_error, 1e-13);
  }
  const auto unequal = collide<2>(law, 0.5, 0.3536, false, 1.0, 2000);
  EXPECT_LT(unequal.momentum_error, 1e-13);
}

// `restitution = e` sets η_n by (4.10)–(4.11) (appendix D varies e through η_n): a collision of
// two d = 1 grains then has that restitution, and table 4.1's e = 0.8 needs η_n ≈ 10.
TEST(DemRestitution, RestitutionKeySetsTheDampingOfTheThesisFormula) {
  const Registry registry = make_registry();
  for (const double e : {0.7, 0.8, 0.9}) {
    const auto plugin = testing::make_plugin<ContactLaw>(registry, PluginKind::kContactLaw,
                                                         "type = \"linear_spring_dashpot\"\nrestitution = " + std::to_string(e) + "\n");
    const LinearSpringDashpot& law = dynamic_cast<const ContactKernel<LinearSpringDashpot>&>(*plugin).law();
    EXPECT_NEAR(law.restitution(0.5, 0.25), e, 1e-12);
    EXPECT_NEAR(collide<2>(law, 0.5, 0.5, false, 1.0, 2000).restitution / e, 1.0, 1e-3) << "e = " << e;
    if (e == 0.8) {
      EXPECT_NEAR(law.normal_damping, 10.0, 0.05);
    }
  }
}

// Sliding without rotation: constant deceleration μg, stop after v0²/(2μg).
TEST(DemFriction, CoulombSlidingBlockDeceleratesAtMuG) {
  const LinearSpringDashpot law = thesis_law();
  const ContactKernel<LinearSpringDashpot> kernel(law);
  const double big = 1e6, r = 0.5, v0 = 1.0, mu = law.friction;
  Grains<3> g;
  g.add_prescribed(at<3>(0, -big), big, 0);
  const double sag = grain_mass<3>(r) / law.normal_stiffness;  // static overlap m g / k_n
  g.add_free(at<3>(0, r - sag), r, {{v0, 0, 0}}, 1);
  g.inv_inertia[1] = 0;  // rotation locked: a block, not a ball
  DemSimulation<3> sim(std::move(g), kernel, settings(1e-4));
  double stop_x = -1, stop_t = -1;
  while (sim.time() < 2.0) {
    sim.step();
    if (std::abs(sim.time() - 0.5) < 0.5e-4) {
      EXPECT_NEAR(sim.grains().velocity[1][0], v0 - mu * 0.5, 1e-3 * v0);
    }
    if (stop_x < 0 && sim.grains().velocity[1][0] <= 0) {
      stop_x = sim.grains().position[1][0];
      stop_t = sim.time();
    }
  }
  EXPECT_NEAR(stop_x / (v0 * v0 / (2 * mu)), 1.0, 1e-3);
  EXPECT_NEAR(stop_t / (v0 / mu), 1.0, 1e-3);
  // At rest the tangential spring holds the grain. It left the spring stretched by μ m g/k_t and,
  // with no tangential damping in the thesis's model, swings back by up to twice that.
  EXPECT_NEAR(sim.grains().position[1][0], stop_x, 2.01 * mu * grain_mass<3>(r) / law.tangential_stiffness);
}

// A ball launched without spin slides, then rolls: t* = 2v0/(7μg), v = 5v0/7 for a sphere;
// t* = v0/(3μg), v = 2v0/3 for a disk (I = m r²/2). Angular momentum about the contact is conserved.
template <int D>
void check_slip_to_roll(double t_expected, double v_expected) {
  const LinearSpringDashpot law = thesis_law();
  const ContactKernel<LinearSpringDashpot> kernel(law);
  const double big = 1e6, r = 0.5, v0 = 1.0;
  Grains<D> g;
  g.add_prescribed(at<D>(0, -big), big, 0);
  Vec<D> v;
  v[0] = v0;
  g.add_free(at<D>(0, r - grain_mass<D>(r) / law.normal_stiffness), r, v, 1);
  DemSimulation<D> sim(std::move(g), kernel, settings(2e-5));
  double t_roll = -1, v_sum = 0;
  int samples = 0;
  while (sim.time() < 4 * t_expected) {
    sim.step();
    const Vec<D> contact = sim.grains().velocity[1] + cross(sim.grains().omega[1], vertical<D>(-r));
    if (t_roll < 0 && contact[0] <= 0) t_roll = sim.time();
    if (sim.time() > 2 * t_expected) {
      v_sum += sim.grains().velocity[1][0];
      ++samples;
    }
  }
  EXPECT_NEAR(t_roll / t_expected, 1.0, 1e-3);
  EXPECT_NEAR(v_sum / samples / v_expected, 1.0, 1e-3);
}
TEST(DemFriction, SphereSlipsThenRollsAtFiveSevenths) { check_slip_to_roll<3>(2.0 / (7 * 0.8), 5.0 / 7.0); }
TEST(DemFriction, DiskSlipsThenRollsAtTwoThirds) { check_slip_to_roll<2>(1.0 / (3 * 0.8), 2.0 / 3.0); }

// Oblique impacts on a flat fixed grain: friction never adds kinetic energy (with rotation), at any
// angle. With damping nothing may be gained at all; an undamped linear spring gains ~1e-7 from the
// integration error at the force kink δ = 0, so there no angle may gain more than the head-on impact.
template <class Law>
void check_oblique(const Law& law, const char* name) {
  const ContactKernel<Law> kernel(law);
  const double big = 1e6, r = 0.5, speed = 1.0;
  double head_on_gain = 0;  // ≤ 0 for damped laws: the bound is then "no gain"
  for (int degrees = 0; degrees <= 90; degrees += 5) {
    const double a = degrees * std::numbers::pi / 180;
    Grains<3> g;
    g.add_prescribed(at<3>(0, -big), big, 0);
    g.add_free(at<3>(0, r + 1e-4), r, {{speed * std::sin(a), 0, -speed * std::cos(a)}}, 1);
    DemSimulation<3> sim(std::move(g), kernel, settings(1e-5, 0.0));
    const double before = sim.kinetic_energy();
    double highest = before;
    for (int s = 0; s < 20000; ++s) {
      sim.step();
      if (sim.contacts().touching() == 0 && s > 10) highest = std::max(highest, sim.kinetic_energy());
    }
    const double gain = highest / before - 1;
    if (degrees == 0) head_on_gain = gain;
    EXPECT_LE(gain, std::max(head_on_gain, 0.0) + 1e-12) << name << " at " << degrees << "°";
  }
}
TEST(DemFriction, ObliqueImpactsNeverGainEnergy) {
  check_oblique(thesis_law(), "linear_spring_dashpot");
  LinearSpringDashpot elastic = thesis_law();
  elastic.normal_damping = 0;
  check_oblique(elastic, "linear_spring_dashpot, η_n = 0");
  check_oblique(HertzMindlin::from_material(2e5, 0.3, 0.8, 0.8, 1.0), "hertz_mindlin");
}

// Hertz (ecosystem.md T5): δ_max = (15 m* v²/(16 E* √R*))^{2/5}, F_max = (4/3)E*√R* δ_max^{3/2},
// t_c = 2 (δ_max/v) (2/5) B(2/5, 1/2).
TEST(DemHertz, ElasticImpactDurationAndPeakForce) {
  const HertzMindlin law = HertzMindlin::from_material(2e5, 0.3, 1.0, 0.0, 1.0);
  for (double speed : {0.2, 1.0}) {
    for (bool fixed : {true, false}) {
      const double r = 0.5, m = grain_mass<3>(r);
      const double m_eff = fixed ? m : m / 2, r_eff = fixed ? r / 2 : r / 2;
      const double star = law.effective_modulus * std::sqrt(r_eff);
      const double delta_max = std::pow(15 * m_eff * speed * speed / (16 * star), 0.4);
      const double f_max = 4.0 / 3.0 * star * std::pow(delta_max, 1.5);
      const double t_c = 2 * delta_max / speed * 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
      EXPECT_NEAR(t_c, 2.868 * std::pow(m_eff * m_eff / (r_eff * std::pow(law.effective_modulus, 2) * speed), 0.2), 1e-3 * t_c);
      HertzMindlin at_speed = law;
      at_speed.impact_velocity = speed;
      const auto hit = collide<3>(at_speed, r, r, fixed, speed, 2000);
      EXPECT_NEAR(hit.duration / t_c, 1.0, 0.01) << "v = " << speed << (fixed ? " on a fixed grain" : "");
      EXPECT_NEAR(hit.peak_force / f_max, 1.0, 0.01);
      EXPECT_NEAR(hit.restitution, 1.0, 1e-4);
    }
  }
}

// Damped Hertz: the dashpot grows as δ^{1/4} like the stiffness, so the collision is self-similar
// and e does not depend on the impact speed; with the factor 2√(5/6) it is the requested e
// (measured: within 3e-5 at 4000 steps per collision).
TEST(DemHertz, RestitutionIsTheRequestedValueAtEverySpeed) {
  for (double requested : {0.5, 0.8, 0.95}) {
    const HertzMindlin law = HertzMindlin::from_material(2e5, 0.3, requested, 0.0, 1.0);
    std::vector<double> measured;  // at v = 0.1, 0.5, 2
    for (double speed : {0.1, 0.5, 2.0}) {
      HertzMindlin at_speed = law;
      at_speed.impact_velocity = speed;
      measured.push_back(collide<3>(at_speed, 0.5, 0.5, true, speed, 4000).restitution);
    }
    for (double e : measured) EXPECT_NEAR(e, requested, 1e-3) << "requested e = " << requested;
  }
}

// T19: during an undamped Hertz impact the energy error, kinetic + (2/5)kδ^{5/2}, falls as dt².
double hertz_energy_error(double resolution) {
  const HertzMindlin law = HertzMindlin::from_material(2e5, 0.3, 1.0, 0.0, 1.0);
  const ContactKernel<HertzMindlin> kernel(law);
  const double r = 0.5, m = grain_mass<3>(r), speed = 1.0;
  const double k = 4.0 / 3.0 * law.effective_modulus * std::sqrt(r / 2);
  const double dt = law.collision_time(m / 2, r / 2) / resolution;
  Grains<3> g;
  g.add_free(at<3>(0, 0), r, {}, 0);
  g.add_free(at<3>(0, 2 * r + 0.37 * speed * dt), r, vertical<3>(-speed), 1);
  DemSimulation<3> sim(std::move(g), kernel, settings(dt, 0.0));
  const double e0 = 0.5 * m * speed * speed;
  double worst = 0;
  for (int s = 0; s < 2 * static_cast<int>(resolution); ++s) {
    sim.step();
    const auto& s_ = sim.grains();
    const double overlap = std::max(0.0, 2 * r - norm(s_.position[1] - s_.position[0]));
    const double e = sim.kinetic_energy() + 0.4 * k * std::pow(overlap, 2.5);
    worst = std::max(worst, std::abs(e / e0 - 1));
  }
  return worst;
}

TEST(DemHertz, EnergyErrorConvergesAtSecondOrder) {
  const double coarse = hertz_energy_error(25), medium = hertz_energy_error(50), fine = hertz_energy_error(100);
  const double order = std::log2(medium / fine);
  EXPECT_NEAR(order, 2.0, 0.3) << coarse << " " << medium << " " << fine;
  EXPECT_NEAR(std::log2(coarse / medium), 2.0, 0.3);
  EXPECT_LT(fine, 1e-3);
}

}  // namespace
}  // namespace vibroheap::dem
