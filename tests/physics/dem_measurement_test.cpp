// Requirement (issue 15, docs/dem.md "Measurements"): what a DEM run measures is a list of
// measurement plugins. A new measurement is one file plus one registration line (the worked
// example docs/examples/centre_of_mass.cpp, compiled here, gives M g z_cm = U_g of the
// potential_energy measurement); a study's [[measurements]] chooses which run, and only those
// write datasets; one listed twice is refused when the study is validated.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <algorithm>

#include "vibroheap/app/plugins.hpp"
#include "vibroheap/config/study_file.hpp"
#include "vibroheap/core/error.hpp"
#include "vibroheap/io/output_file.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {

// What framework/measurements/register.cpp would hold for the example: its one line.
void register_example_measurement(Registry& registry) { VIBROHEAP_REGISTER(measurement, centre_of_mass); }

namespace {

namespace fs = std::filesystem;

// A reduced 2D heap: R = 16 d, 40 √(d/g) of settling, 0.1 s of vibration after a 0.05 s ramp.
const std::string kReducedHeap = R"(type = "dem_heap"
radius = 8.0
settle_time = 40.0
vibration_time = 0.1
snapshot_interval = 0.02
positions = [2.0, 4.0, 6.0]
threads = 1
[excitation]
type = "sinusoidal"
ramp_time = 0.05
)";

class DemMeasurements : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vibroheap_measurement_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  RunResult run(const Registry& registry, const std::string& measurements) {
    RunOptions options;
    options.out_dir = dir_ / "run";
    options.quiet = true;
    options.plot = false;
    return run_study(parse_study_text(kReducedHeap + measurements, (dir_ / "study.toml").string()), registry, options);
  }
  fs::path dir_;
};

TEST_F(DemMeasurements, ANewMeasurementIsOneFileAndOneRegistrationLine) {
  Registry registry = make_registry();
  register_example_measurement(registry);
  const RunResult r = run(registry, "[[measurements]]\ntype = \"potential_energy\"\n[[measurements]]\ntype = \"centre_of_mass\"\n");
  const InputFile in(r.data_file);
  const auto t_cm = in.read_reals("/observables/centre_of_mass_height/time");
  const auto z_cm = in.read_reals("/observables/centre_of_mass_height/value");
  const auto mass = in.read_reals("/observables/centre_of_mass_mass/value");
  const auto t_u = in.read_reals("/observables/potential_energy/time");
  const auto u = in.read_reals("/observables/potential_energy/value");
  ASSERT_GT(z_cm.size(), 5u);
  // Profile frames (0.02 s) fall on every fourth period end (0.005 s): there M g z_cm = U_g.
  int compared = 0;
  for (std::size_t i = 0; i < t_cm.size(); ++i)
    for (std::size_t j = 0; j < t_u.size(); ++j)
      if (t_u[j] == t_cm[i]) {
        EXPECT_NEAR(mass[i] * 9.8 * z_cm[i], u[j], 1e-12 * std::fabs(u[j])) << "t = " << t_cm[i];
        ++compared;
      }
  EXPECT_GE(compared, 5);
  // The heap relaxes: its centre of mass sinks.
  EXPECT_LT(z_cm.back(), z_cm.front());
  // Only the listed measurements wrote datasets.
  for (const char* absent : {"/observables/vibration_power/value", "/observables/kinetic_energy/value", "/particles/grains/position/value",
                             "/profiles/h/value", "/observables/velocity_profile/value"})
    EXPECT_FALSE(in.exists(absent)) << absent;
  EXPECT_EQ(in.string_attribute("/heap", "measurements"), "potential_energy, centre_of_mass");
}

// Requirement (issue 36): "one file and one line" holds: a registered measurement joins the default
// list of a study that leaves [[measurements]] out (the list once was typed into dem_heap.cpp).
TEST_F(DemMeasurements, ARegisteredMeasurementJoinsTheDefaultList) {
  Registry registry = make_registry();
  register_example_measurement(registry);
  const StudyFile f = load_study_file(VIBROHEAP_SOURCE_DIR "/studies/dem_heap_2d/study.toml");
  const ParameterSet config = resolve_study(f, registry);
  std::vector<std::string> types;
  for (const ParameterSet& m : config.plugins("measurements")) types.push_back(m.type());
  EXPECT_EQ(types, registry.names(PluginKind::kMeasurement));
  EXPECT_NE(std::find(types.begin(), types.end(), "centre_of_mass"), types.end());
}

TEST_F(DemMeasurements, AMeasurementListedTwiceIsRefusedWhenTheStudyIsValidated) {
  const Registry registry = make_registry();
  try {
    run(registry, "[[measurements]]\ntype = \"outflow\"\n[[measurements]]\ntype = \"outflow\"\n");
    FAIL() << "a measurement listed twice ran";
  } catch (const std::exception& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'outflow' is listed twice; each measurement writes its own datasets: list it once"), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(dir_ / "run/run.h5"));
}

TEST_F(DemMeasurements, TheDefaultListIsEveryShippedMeasurement) {
  // Leaving [[measurements]] out measures what dem_heap always measured (the stored reduced run of
  // DemHeap.SameSeedGivesTheStoredReferenceRun checks its bits); `vibroheap list measurement` shows them.
  const Registry registry = make_registry();
  const StudyFile file = parse_study_text(kReducedHeap, "study.toml");
  const ParameterSet p = validate_study(file, registry);
  std::vector<std::string> listed;
  for (const ParameterSet& m : p.plugins("measurements")) listed.push_back(m.type());
  std::vector<std::string> shipped = registry.names(PluginKind::kMeasurement);
  std::sort(listed.begin(), listed.end());
  EXPECT_EQ(listed, shipped);
}

}  // namespace
}  // namespace vibroheap
