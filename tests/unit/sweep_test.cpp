// Requirement (issue 14): a [sweep] table or --sweep gives the expected point lists — grid is the
// cartesian product with the first axis slowest, zip runs the axes in lock-step, seeds replicate
// every point — and malformed sweeps are refused with located messages before anything runs.

#include <gtest/gtest.h>

#include "vibroheap/config/study_file.hpp"
#include "vibroheap/ensemble/sweep.hpp"

namespace vibroheap {
namespace {

std::vector<std::string> names(const std::string& text, const std::vector<std::string>& cli = {}) {
  StudyFile f = parse_study_text(text, "s.toml");
  const EnsembleSpec spec = take_ensemble(f, cli);
  std::vector<std::string> out;
  for (const SweepPoint& p : sweep_points(spec)) out.push_back(p.name);
  return out;
}

std::string error_of(const std::string& text, const std::vector<std::string>& cli = {}) {
  try {
    names(text, cli);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Sweep, GridIsTheCartesianProductWithTheFirstAxisSlowest) {
  EXPECT_EQ(names("type = \"x\"\n[sweep]\nexcitation.amplitude = [0.03, 0.04]\n\"fits.0.friction\" = [0.3, 0.4, 0.5]\n"),
            (std::vector<std::string>{"000-excitation.amplitude=0.03,fits.0.friction=0.3",
                                      "001-excitation.amplitude=0.03,fits.0.friction=0.4",
                                      "002-excitation.amplitude=0.03,fits.0.friction=0.5",
                                      "003-excitation.amplitude=0.04,fits.0.friction=0.3",
                                      "004-excitation.amplitude=0.04,fits.0.friction=0.4",
                                      "005-excitation.amplitude=0.04,fits.0.friction=0.5"}));
}

TEST(Sweep, ZipRunsTheAxesInLockStepAndSeedsReplicateEachPoint) {
  EXPECT_EQ(names("type = \"x\"\n[sweep]\nmode = \"zip\"\nseeds = 2\na = [1, 2]\nb.type = [\"p\", \"q\"]\n"),
            (std::vector<std::string>{"000-a=1,b.type=p,seed=1", "001-a=1,b.type=p,seed=2", "002-a=2,b.type=q,seed=1",
                                      "003-a=2,b.type=q,seed=2"}));
}

TEST(Sweep, CommandLineAxesSplitOnTopLevelCommasAndReplaceTheFilesAxis) {
  StudyFile f = parse_study_text("type = \"x\"\n[sweep]\na = [1, 2, 3]\n", "s.toml");
  const EnsembleSpec spec = take_ensemble(f, {"a=5,6", "positions=[1.0, 2.0],[3.5]", "excitation.type=sinusoidal,random_acoustic"});
  const auto points = sweep_points(spec);
  ASSERT_EQ(points.size(), 8u);
  EXPECT_EQ(points[0].assignments(), (std::vector<std::string>{"a=5", "positions=[1.0, 2.0]", "excitation.type=\"sinusoidal\""}));
  EXPECT_EQ(points[7].assignments(), (std::vector<std::string>{"a=6", "positions=[3.5]", "excitation.type=\"random_acoustic\""}));
  EXPECT_EQ(f.root.get("sweep"), nullptr) << "the point's study no longer holds [sweep]";
}

TEST(Sweep, AValueReadsBackToTheSameBits) {
  StudyFile f = parse_study_text("type = \"x\"\n[sweep]\na = [0.1, 50.265482457436690, 1e-300]\n", "s.toml");
  const auto points = sweep_points(take_ensemble(f, {}));
  for (const SweepPoint& p : points) {
    StudyFile g = parse_study_text("type = \"x\"\n", "g.toml");
    apply_override(g, p.assignments()[0]);
    EXPECT_EQ(g.root.get("a")->real, p.values[0].second.real) << p.assignments()[0];
  }
}

TEST(Sweep, PointNamesWriteNumbersAsAPhysicistWould) {
  // Was: the shortest %g that read back, so radius = 40.0 named its point "radius=4e+01".
  EXPECT_EQ(names("type = \"x\"\n[sweep]\nmode = \"zip\"\nradius = [40.0, 80.0, 0.5]\nk = [2e5, 1e-7, 0.1]\n"),
            (std::vector<std::string>{"000-radius=40.0,k=2e+05", "001-radius=80.0,k=1e-07", "002-radius=0.5,k=0.1"}));
  EXPECT_EQ(exact_number_str(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(exact_number_str(200.0), "200");
}

// Requirement (issue 36): a table-valued sweep names its points readably (was
// `laws.0=type_____ndt____efficiency____0.068___fr`), two different tables never share a name, and
// no name outgrows a file name's 255 bytes (a long one was an "internal" error).
TEST(Sweep, PointNamesOfTablesAreReadableDistinctAndShort) {
  const auto table = names("type = \"x\"\n[sweep]\n\"laws.0\" = [{type = \"ndt\", efficiency = 0.068, friction = 0.45}, "
                           "{type = \"ndt\", efficiency = 0.07, friction = 0.45}, {efficiency = 0.1}]\npositions = [[1.0, 2.0]]\n");
  ASSERT_EQ(table.size(), 3u);
  EXPECT_EQ(table[0].rfind("000-laws.0=ndt~", 0), 0u) << table[0];
  EXPECT_EQ(table[2].rfind("002-laws.0=table~", 0), 0u) << table[2];
  EXPECT_NE(table[0].find(",positions=list2~"), std::string::npos) << table[0];
  EXPECT_NE(table[0].substr(0, 22), table[1].substr(0, 22)) << "different tables, different hashes";
  EXPECT_EQ(names("type = \"x\"\n[sweep]\n\"laws.0\" = [{type = \"ndt\", efficiency = 0.068}]\n"),
            names("type = \"x\"\n[sweep]\n\"laws.0\" = [{type = \"ndt\", efficiency = 0.068}]\n"))
      << "the hash is stable";
  std::string many = "type = \"x\"\n[sweep]\nmode = \"zip\"\n";
  for (int k = 0; k < 30; ++k) many += "a_rather_long_key_name_" + std::to_string(k) + " = [\"" + std::string(30, 'v') + "\", \"w\"]\n";
  const auto long_names = names(many);
  ASSERT_EQ(long_names.size(), 2u);
  for (const auto& n : long_names) {
    EXPECT_LE(n.size(), 160u) << n;
    EXPECT_EQ(n[n.size() - 7], '~') << n;
  }
  EXPECT_NE(long_names[0].substr(4), long_names[1].substr(4));
}

TEST(Sweep, PointsAreMadeOnDemandAndASweepBeyondTheBoundIsRefusedWithItsSize) {
  StudyFile f = parse_study_text("type = \"x\"\n[sweep]\na = [1, 2, 3]\nb = [4, 5]\nseeds = 2\n", "s.toml");
  const EnsembleSpec spec = take_ensemble(f, {});
  ASSERT_EQ(sweep_point_count(spec), 12u);
  const auto all = sweep_points(spec);
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(sweep_point(spec, i).name, all[i].name);
  EXPECT_EQ(all[7].name, "007-a=2,b=5,seed=2");
  EXPECT_EQ(error_of("type = \"x\"\n[sweep]\na = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\nseeds = 100000\n"),
            "error: s.toml:2:1: the sweep has 1e+06 points (10 (a) × 100000 seeds); one sweep directory holds at most 100000 "
            "(each point is a directory, a process and a row of the table)\n"
            "  split it into several sweeps (e.g. one per value of the first axis), or coarsen an axis\n");
}

TEST(Sweep, MalformedSweepsAreRefusedWithTheirPlace) {
  EXPECT_EQ(error_of("type = \"x\"\n[sweep]\nmode = \"zip\"\na = [1, 2]\nb = [1, 2, 3]\n"),
            "error: s.toml:5:1: zip sweep: 'b' has 3 values but 'a' has 2\n"
            "  zip runs the axes in lock-step, so every axis needs the same number of values; or use mode = \"grid\"\n");
  EXPECT_EQ(error_of("type = \"x\"\n[sweep]\na = 0.04\n"),
            "error: s.toml:3:5: sweep.a: expected an array of the values to sweep, got real 0.04\n"
            "  example: [sweep] excitation.amplitude = [0.03, 0.04, 0.05]\n");
  EXPECT_EQ(error_of("type = \"x\"\n[sweep]\nmode = \"product\"\na = [1]\n"),
            "error: s.toml:3:8: sweep.mode = \"product\" is not one of \"grid\", \"zip\"\n"
            "  grid: every combination of the axes; zip: the axes in lock-step (equal lengths)\n");
  EXPECT_NE(error_of("type = \"x\"\n", {"a"}).find("--sweep a: expected KEY=V1,V2,..."), std::string::npos);
  EXPECT_NE(error_of("type = \"x\"\n[sweep]\nseeds = 0\n").find("sweep.seeds = 0: expected an integer 1"), std::string::npos);
}

}  // namespace
}  // namespace vibroheap
