// Issue 16: LAMMPS as vibroheap's scale-out engine runs the same physics. Two-grain head-on impacts
// give the same restitution and contact duration in both engines to 1e-6, for both contact laws;
// oblique ones differ by LAMMPS's torque lever arm (r − δ/2) only; a base grain follows every exported excitation as the plugin moves it. Tests that need
// `lmp` skip with a message where it is not installed (scripts/setup.sh installs it).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "../physics/dem_test_support.hpp"
#include "vibroheap/app/plugins.hpp"
#include "vibroheap/dem/lammps.hpp"
#include "vibroheap/excitation/excitation.hpp"

namespace vibroheap::dem::testing {
namespace {

namespace fs = std::filesystem;

bool have_lammps() {
  try {
    lammps_executable();
    return true;
  } catch (const Error&) {
    return false;
  }
}
#define REQUIRE_LAMMPS()                                                                            \
  if (!have_lammps()) GTEST_SKIP() << "lmp is not installed (apt-get install lammps openmpi-bin; " \
                                      "bash scripts/setup.sh does this)"

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("vibroheap_lammps_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Runs `deck` with LAMMPS in `dir` (no MPI); LAMMPS errors fail the test with their message.
void run_deck(const fs::path& dir, const std::string& deck) {
  std::ofstream(dir / "in.test") << deck;
  Progress quiet(true);
  run_lammps(dir, "in.test", "log.lammps", LammpsLaunch{}, {}, quiet);
}

std::vector<std::vector<double>> table(const fs::path& file) { return read_lammps_table({file}); }

std::string header(int D) {
  std::ostringstream o;
  o << "units lj\natom_style sphere\natom_modify map array\ndimension " << D << "\nboundary " << (D == 2 ? "f f p" : "f f f") << "\nnewton off\n"
    << "comm_modify vel yes\nregion box block -5 5 -5 5 " << (D == 2 ? "-0.5 0.5" : "-5 5") << "\ncreate_box 2 box\n";
  return o.str();
}

// One impact: grain 1 (d = 1) at rest at the origin, grain 2 (diameter d2) just touching above it,
// approaching at `vn` with tangential speed `vt`; no gravity. Returns e, the contact steps and the
// tangential impulse on grain 2, from both engines.
struct Outcome {
  double restitution, contact_steps, tangential_impulse;
};

template <int D>
Outcome vibroheap_impact(const ContactLaw& law, double d2, double vn, double vt, double dt, int steps) {
  Grains<D> g;
  g.add_free(at<D>(0, 0), 0.5, Vec<D>{}, 0);
  const double gap = 0.5 + 0.5 * d2 + 1e-9;
  Vec<D> v = at<D>(vt, -vn);
  g.add_free(at<D>(0, gap), 0.5 * d2, v, 1);
  DemSettings s = settings(dt, 0.0);
  DemSimulation<D> sim(std::move(g), law, s);
  int contact = 0;
  for (int k = 0; k < steps; ++k) {
    sim.step();
    const Vec<D> r = sim.grains().position[1] - sim.grains().position[0];
    if (std::sqrt(norm2(r)) < 0.5 + 0.5 * d2) ++contact;
  }
  const auto& G = sim.grains();
  const double m2 = G.mass(1);
  const Vec<D> rel = G.velocity[1] - G.velocity[0];
  return {rel[D - 1] / vn, double(contact), m2 * (G.velocity[1][0] - vt)};
}

template <int D>
Outcome lammps_impact(const ContactLaw& law, double d2, double vn, double vt, double dt, int steps, const std::string& name) {
  const fs::path dir = scratch(name);
  std::string refusal;
  const std::string coeff = law.lammps_pair_coeff(refusal);
  EXPECT_FALSE(coeff.empty()) << refusal;
  const double gap = 0.5 + 0.5 * d2 + 1e-9;
  std::ostringstream o;
  o.precision(17);
  o << header(D) << "create_atoms 1 single 0 0 0\ncreate_atoms 1 single 0 " << (D == 2 ? gap : 0.0) << " " << (D == 2 ? 0.0 : gap) << "\n"
    << "set atom 1 diameter 1\nset atom 2 diameter " << d2 << "\n"
    << "set group all " << (D == 2 ? "density/disc " : "density ") << (D == 2 ? 4 / M_PI : 6 / M_PI) << "\n"
    << "group two id 2\nvelocity two set " << vt << " " << (D == 2 ? -vn : 0.0) << " " << (D == 2 ? 0.0 : -vn) << "\n"
    << "pair_style granular\npair_coeff * * " << coeff << "\n"
    << "neighbor 0.3 bin\nneigh_modify delay 0 every 1 check yes\n"
    << "fix integ all nve/sphere" << (D == 2 ? " disc\nfix plane all enforce2d\n" : "\n") << "timestep " << dt << "\n"
    << "variable dist equal sqrt((x[2]-x[1])^2+(y[2]-y[1])^2+(z[2]-z[1])^2)\n"
    << "variable touching equal v_dist<" << 0.5 + 0.5 * d2 << "\n"
    << "fix count all ave/time 1 " << steps << " " << steps << " v_touching file touching.txt format \" %.17g\"\n"
    << "run " << steps << "\n"
    << "print \"$(vx[1]:%.17g) $(vx[2]:%.17g) $(v" << (D == 2 ? "y" : "z") << "[1]:%.17g) $(v" << (D == 2 ? "y" : "z")
    << "[2]:%.17g) $(mass[2]:%.17g)\" file final.txt\n";
  run_deck(dir, o.str());
  const auto f = table(dir / "final.txt").at(0);
  Outcome out{(f[3] - f[2]) / vn, table(dir / "touching.txt").at(0).at(1) * steps, f[4] * (f[1] - vt)};
  fs::remove_all(dir);
  return out;
}

template <int D>
void compare_impacts(const ContactLaw& law, const std::string& name) {
  // Head-on between equal and unequal grains, and oblique (tangential speed half the normal one).
  struct Case {
    double d2, vn, vt;
  };
  for (const Case c : {Case{1.0, 1.0, 0.0}, Case{0.75, 1.0, 0.0}, Case{1.0, 1.0, 0.5}, Case{0.8, 0.7, 0.6}}) {
    const double dt = 2e-5;
    const int steps = 3000;  // a collision lasts about 0.02 √(d/g)
    const Outcome ours = vibroheap_impact<D>(law, c.d2, c.vn, c.vt, dt, steps);
    const Outcome theirs = lammps_impact<D>(law, c.d2, c.vn, c.vt, dt, steps, name + std::to_string(D));
    SCOPED_TRACE(name + " " + std::to_string(D) + "D, d2 = " + std::to_string(c.d2) + ", v_t = " + std::to_string(c.vt));
    EXPECT_GT(ours.restitution, 0.1);
    EXPECT_NEAR(theirs.contact_steps, ours.contact_steps, 0.5);
    if (c.vt == 0) {
      EXPECT_NEAR(theirs.restitution, ours.restitution, 1e-6 * ours.restitution);
    } else {
      // LAMMPS's pair granular applies the tangential force's torque at r_i − δ/2, the thesis's
      // (4.7) and vibroheap at r_i: the spin, and through it the tangential impulse, differ by
      // O(δ/d) (measured 0.1–0.9 %, docs/lammps.md), and e by up to 3e-5 through the Coulomb cap.
      EXPECT_LT(ours.tangential_impulse, 0);
      EXPECT_NEAR(theirs.restitution, ours.restitution, 6e-5 * ours.restitution);
      EXPECT_NEAR(theirs.tangential_impulse, ours.tangential_impulse, 0.015 * std::fabs(ours.tangential_impulse));
    }
  }
}

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

TEST(LammpsContact, ImpactsMatchVibroheapForTheLinearSpringDashpot) {
  REQUIRE_LAMMPS();
  const auto law = make_plugin<ContactLaw>(registry(), PluginKind::kContactLaw, "type = \"linear_spring_dashpot\"\n");
  compare_impacts<2>(*law, "lsd");
  compare_impacts<3>(*law, "lsd");
}

TEST(LammpsContact, ImpactsMatchVibroheapForHertzMindlin) {
  REQUIRE_LAMMPS();
  const auto law = make_plugin<ContactLaw>(registry(), PluginKind::kContactLaw, "type = \"hertz_mindlin\"\nrestitution = 0.7\n");
  compare_impacts<2>(*law, "hm");
  compare_impacts<3>(*law, "hm");
}

TEST(LammpsContact, ARestitutionLammpsCannotExpressIsRefusedWithItsReason) {
  const auto law = make_plugin<ContactLaw>(registry(), PluginKind::kContactLaw, "type = \"hertz_mindlin\"\nrestitution = 1.0\n");
  std::string refusal;
  EXPECT_EQ(law->lammps_pair_coeff(refusal), "");
  EXPECT_NE(refusal.find("tsuji"), std::string::npos) << refusal;
}

// Every registered excitation (the list comes from the registry, so a new one is tested by being
// registered): the base grain's height in LAMMPS against motion(t) at 100 times, or, for one
// without a LAMMPS form, a refusal that says why.
TEST(LammpsExcitation, TheBaseFollowsEveryExportedExcitation) {
  REQUIRE_LAMMPS();
  const DemUnits units;
  // Settings that keep each run short (a ramp of 0.01 s instead of 0.5 s); absent: the defaults.
  const std::map<std::string, std::string> short_run{
      {"sinusoidal", "ramp_time = 0.01\n"},
      {"square_wave", "ramp_time = 0.01\n"},
      {"seismic_decay", "source = \"direct\"\npeak_velocity = 0.05\nfrequency = 200.0\nquality_factor = 5.0\n"},
      {"random_acoustic", "gamma_rms = 2.0\nmodes = 8\nramp_time = 0.01\n"}};
  int followed = 0;
  for (const std::string& name : registry().names(PluginKind::kExcitation)) {
    const std::string toml = "type = \"" + name + "\"\n" + (short_run.count(name) ? short_run.at(name) : "");
    SCOPED_TRACE(toml);
    const auto e = make_plugin<Excitation>(registry(), PluginKind::kExcitation, toml);
    const LammpsMotion m = e->lammps_motion();
    if (m.position.empty()) {
      EXPECT_FALSE(m.refusal.empty()) << name << " has no LAMMPS form and says nothing about why";
      continue;
    }
    ++followed;
    const double start = std::min(-0.005, e->start_time() + 0.002), dt = 1e-3;  // through the ramp's end into steady shaking
    const int every = 10, samples = 100;
    const fs::path dir = scratch("drive");
    std::ostringstream o;
    o << header(2) << "create_atoms 2 single 0 0 0\nset atom 1 diameter 1\ngroup base type 2\ntimestep " << dt << "\n"
      << lammps_drive_lines(m, 2, start, dt, units)
      << "dump d all custom " << every << " base.dump id type x y radius vx vy\ndump_modify d format float %.17g\n"
      << "run " << every * samples << "\n";
    run_deck(dir, o.str());
    int n = 0;
    double worst = 0, worst_v = 0;
    read_lammps_dump_frames({dir / "base.dump"}, [&](const DumpFrame& f) {
      if (f.timestep == 0) return;  // fix move places the grain from the first step on
      const double t = start + double(f.timestep) * dt * units.time();
      const BaseMotion want = e->motion(t);
      worst = std::max(worst, std::fabs(f.position[0][1] - want.position / units.length));
      worst_v = std::max(worst_v, std::fabs(f.velocity[0][1] - want.velocity / units.velocity()));
      ++n;
    });
    EXPECT_EQ(n, samples);
    EXPECT_LT(worst, 1e-9) << "position [d]";
    EXPECT_LT(worst_v, 1e-9) << "velocity [sqrt(g d)]";
    fs::remove_all(dir);
  }
  EXPECT_GE(followed, 4) << "the four shipped excitations all have a LAMMPS form (docs/lammps.md)";
}

// An excitation plugin without a LAMMPS form is refused with the reason (the default).
TEST(LammpsExcitation, APluginWithoutALammpsFormSaysSo) {
  struct Constant final : Excitation {
    BaseMotion motion(double) const override { return {}; }
    double vibration_velocity(double) const override { return 0; }
    double gamma(double) const override { return 0; }
    double gravity() const override { return 9.8; }
    double max_frequency() const override { return 1; }
  } constant;
  const LammpsMotion m = constant.lammps_motion();
  EXPECT_TRUE(m.position.empty());
  EXPECT_NE(m.refusal.find("lammps_motion"), std::string::npos);
}

}  // namespace
}  // namespace vibroheap::dem::testing
