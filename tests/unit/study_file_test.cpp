// Requirement (issue 2, docs/architecture.md "Study files"): a study file is validated completely before anything runs;
// defaults fill what is absent; --set overrides apply and are recorded; all problems come at once,
// sorted by position, each with file:line:col.

#include <gtest/gtest.h>

#include "vibroheap/app/plugins.hpp"
#include "vibroheap/config/study_file.hpp"

namespace vibroheap {
namespace {

const Registry& registry() {
  static const Registry r = make_registry();
  return r;
}

TEST(StudyFile, DefaultsFillAbsentKeysAndNestedPluginDefaultsApply) {
  const StudyFile f = parse_study_text("type = \"excitation_trace\"\nend_time = 0.01\n", "s.toml");
  const ParameterSet p = resolve_study(f, registry());
  EXPECT_EQ(p.type(), "excitation_trace");
  EXPECT_EQ(p.integer("seed"), 1);
  EXPECT_EQ(p.plugin("excitation").type(), "sinusoidal");
  EXPECT_DOUBLE_EQ(p.plugin("excitation").si("amplitude"), 0.04e-3);
  EXPECT_EQ(p.plugin("excitation").path(), "excitation");
}

TEST(StudyFile, IntegersAreAcceptedForRealsAndIntegralRealsForIntegers) {
  const StudyFile f = parse_study_text(
      "type = \"excitation_trace\"\nend_time = 1\nseed = 1e3\n[excitation]\ntype = \"sinusoidal\"\nfrequency = 100\n", "s.toml");
  const ParameterSet p = resolve_study(f, registry());
  EXPECT_DOUBLE_EQ(p.real("end_time"), 1.0);
  EXPECT_EQ(p.integer("seed"), 1000);
  EXPECT_DOUBLE_EQ(p.plugin("excitation").real("frequency"), 100.0);
}

TEST(StudyFile, OverridesReplaceCreateAndAreRecorded) {
  StudyFile f = parse_study_text("type = \"excitation_trace\"\nend_time = 0.01\n", "s.toml");
  apply_override(f, "excitation.type=seismic_decay");  // bare word: taken as a string
  apply_override(f, "excitation.frequency=25");
  apply_override(f, "end_time=2.5");
  const ParameterSet p = resolve_study(f, registry());
  EXPECT_EQ(p.plugin("excitation").type(), "seismic_decay");
  EXPECT_DOUBLE_EQ(p.plugin("excitation").real("frequency"), 25.0);
  EXPECT_DOUBLE_EQ(p.real("end_time"), 2.5);
  EXPECT_EQ(f.overrides, (std::vector<std::string>{"excitation.type=seismic_decay", "excitation.frequency=25", "end_time=2.5"}));
  EXPECT_EQ(p.plugin("excitation").where("frequency").file, "--set excitation.frequency=25");
}

TEST(StudyFile, MalformedOverrideIsAnError) {
  StudyFile f = parse_study_text("type = \"excitation_trace\"\nend_time = 0.01\n", "s.toml");
  try {
    apply_override(f, "end_time");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "error: --set end_time: expected key.path=value\n  example: --set excitation.amplitude=0.05\n");
  }
  try {
    apply_override(f, "end_time.x=1");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "error: --set end_time.x=1: 'end_time' is a real, not a table, so 'end_time.x' cannot be set\n");
  }
}

TEST(StudyFile, EveryProblemIsReportedAtOnceInFileOrder) {
  const StudyFile f = parse_study_text(
      "type = \"excitation_trace\"\n"
      "end_tme = 0.01\n"
      "[excitation]\n"
      "type = \"sinusoidal\"\n"
      "frequency = -3\n"
      "amplitude = \"big\"\n",
      "s.toml");
  try {
    resolve_study(f, registry());
    FAIL() << "invalid study accepted";
  } catch (const ConfigError& e) {
    const auto& items = e.diagnostics().items();
    ASSERT_EQ(items.size(), 4u) << e.what();  // unknown key, missing end_time, range, type
    const std::string text = e.what();
    const auto p1 = text.find("s.toml:1:1: missing required key 'end_time'");
    const auto p2 = text.find("s.toml:2:1: unknown key 'end_tme' in study 'excitation_trace'; did you mean 'end_time'?");
    const auto p3 = text.find("s.toml:5:13: excitation.frequency = -3.0 violates frequency > 0");
    const auto p4 = text.find("s.toml:6:13: excitation.amplitude: expected a number (mm), got string \"big\"");
    ASSERT_NE(p1, std::string::npos) << text;
    ASSERT_NE(p2, std::string::npos) << text;
    ASSERT_NE(p3, std::string::npos) << text;
    ASSERT_NE(p4, std::string::npos) << text;
    EXPECT_LT(p1, p2);
    EXPECT_LT(p2, p3);
    EXPECT_LT(p3, p4);
    EXPECT_EQ(e.category(), ErrorCategory::kUsage);
  }
}

TEST(StudyFile, CrossParameterRulesReportThroughThePlugin) {
  const StudyFile f = parse_study_text(
      "type = \"excitation_trace\"\nend_time = 0.01\n[excitation]\ntype = \"random_acoustic\"\n"
      "rms_acceleration = 10.0\ngamma_rms = 1.0\n",
      "s.toml");
  try {
    resolve_study(f, registry());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("s.toml:6:13: excitation.gamma_rms = 1.0: give exactly one of rms_acceleration and gamma_rms"),
              std::string::npos)
        << e.what();
  }
}

TEST(StudyFile, ResolvedConfigIsJson) {
  const StudyFile f = parse_study_text("type = \"excitation_trace\"\nend_time = 0.5\n", "s.toml");
  EXPECT_EQ(resolve_study(f, registry()).to_json(),
            "{\"type\":\"excitation_trace\",\"end_time\":0.5,\"seed\":1,\"excitation\":{\"type\":\"sinusoidal\","
            "\"amplitude\":0.04,\"frequency\":200.0,\"gravity\":9.8,\"ramp_time\":0.5}}");
}

TEST(StudyFile, SuggestionsUseEditDistance) {
  EXPECT_EQ(did_you_mean("hertz_mindin", {"hertz_mindlin", "linear_spring_dashpot"}), "did you mean 'hertz_mindlin'?");
  EXPECT_EQ(did_you_mean("amplitdue", {"amplitude", "frequency"}), "did you mean 'amplitude'?");
  EXPECT_EQ(did_you_mean("zzz", {"amplitude", "frequency"}), "");
}

}  // namespace
}  // namespace vibroheap
