// Requirement (issue 4, docs/profile-csv.md): lab profile CSV import round-trips a profile sequence
// exactly in both forms, converts declared units, and reports each kind of malformed input — bad
// number, missing column, non-monotonic time, unknown unit, missing header — with its line.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "vibroheap/analysis/profile_sequence.hpp"
#include "vibroheap/core/error.hpp"

namespace vibroheap {
namespace {

std::filesystem::path temp(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("vibroheap_csv_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir / name;
}

std::filesystem::path write(const std::string& name, const std::string& text) {
  const auto p = temp(name);
  std::ofstream(p) << text;
  return p;
}

ProfileSequence sample() {
  ProfileSequence s{.geometry = Geometry::kAxisymmetric, .r = {0.25e-3, 0.75e-3, 1.25e-3}, .times = {}, .h = {}};
  const std::vector<double> a{1.0 / 3.0 * 1e-2, 0.0091, 0.0089}, b{0.0098, 2.0 / 7.0 * 1e-2, 0.0087};
  s.add_frame(0.0, a);
  s.add_frame(0.1 / 3.0, b);
  return s;
}

TEST(ProfileCsv, RoundTripsExactlyInBothForms) {
  for (CsvForm form : {CsvForm::kLong, CsvForm::kWide}) {
    const auto p = temp(form == CsvForm::kLong ? "long.csv" : "wide.csv");
    write_profiles_csv(sample(), p, form);
    const ProfileSequence back = read_profiles_csv(p);
    EXPECT_EQ(back.geometry, Geometry::kAxisymmetric);
    EXPECT_EQ(back.r, sample().r);
    EXPECT_EQ(back.times, sample().times);
    EXPECT_EQ(back.h, sample().h);
  }
}

TEST(ProfileCsv, DeclaredUnitsAreConverted) {
  const auto p = write("mm.csv", "# geometry: planar\n# units: time=ms, r=mm, h=mm\ntime,r,h\n0,1,10\n0,2,9\n20,1,9.5\n20,2,8.5\n");
  const ProfileSequence s = read_profiles_csv(p);
  EXPECT_EQ(s.geometry, Geometry::kPlanar);
  EXPECT_EQ(s.times, (std::vector<double>{0.0, 0.02}));
  EXPECT_DOUBLE_EQ(s.r[1], 2e-3);
  EXPECT_DOUBLE_EQ(s.frame(1)[1], 8.5e-3);
}

std::string error_of(const std::string& text) {
  try {
    read_profiles_csv(write("bad.csv", text));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

const std::string kHead = "# geometry: axisymmetric\n# units: time=s, r=mm, h=mm\n";

TEST(ProfileCsv, BadNumber) {
  EXPECT_EQ(error_of(kHead + "time,r,h\n0,1,10\n0,2,9,\n"),
            "error: " + temp("bad.csv").string() + ":5:7: extra column: expected 3 values, got 4\n");
  EXPECT_EQ(error_of(kHead + "time,r,h\n0,1,10\n0,2,9.x\n"),
            "error: " + temp("bad.csv").string() + ":5:5: bad number '9.x' for h\n");
  EXPECT_EQ(error_of(kHead + "time,r,h\n0,1,nan\n"),
            "error: " + temp("bad.csv").string() + ":4:5: missing value for h\n  every cell must hold a number\n");
}

TEST(ProfileCsv, MissingColumn) {
  EXPECT_EQ(error_of(kHead + "time,r,h\n0,1,10\n0,2\n"),
            "error: " + temp("bad.csv").string() + ":5:4: missing column: expected 3 values, got 2\n");
  EXPECT_EQ(error_of(kHead + "time,1,2,3\n0,10,9,8\n0.02,10,9\n"),
            "error: " + temp("bad.csv").string() + ":5:10: missing column: expected 4 values, got 3\n");
}

TEST(ProfileCsv, NonMonotonicTime) {
  EXPECT_EQ(error_of(kHead + "time,1,2\n0.1,10,9\n0.05,10,9\n"),
            "error: " + temp("bad.csv").string() + ":5:1: time must increase from row to row: 0.05 follows 0.1\n");
  EXPECT_EQ(error_of(kHead + "time,r,h\n0.1,1,10\n0.1,2,9\n0.0,1,10\n"),
            "error: " + temp("bad.csv").string() + ":6:1: time must not decrease: 0.0 follows 0.1\n");
}

TEST(ProfileCsv, UnknownUnit) {
  EXPECT_EQ(error_of("# geometry: axisymmetric\n# units: time=s, r=mn, h=mm\ntime,r,h\n"),
            "error: " + temp("bad.csv").string() + ":2:20: unknown unit 'mn' for r; valid: m, mm, um; did you mean 'mm'?\n");
}

TEST(ProfileCsv, MissingHeaderLines) {
  EXPECT_EQ(error_of("time,r,h\n0,1,10\n"),
            "error: " + temp("bad.csv").string() + ":1:1: missing '# geometry: planar|axisymmetric' before the column header\n"
            "  a profile file starts with:\n  # geometry: axisymmetric\n  # units: time=s, r=mm, h=mm\n");
  EXPECT_EQ(error_of("# geometry: axisymetric\n"),
            "error: " + temp("bad.csv").string() +
                ":1:13: unknown geometry 'axisymetric'; expected planar or axisymmetric; did you mean 'axisymmetric'?\n");
  EXPECT_EQ(error_of(kHead + "time,r,h\n0,1,10\n0,2,9\n0.1,1,10\n0.1,3,9\n"),
            "error: " + temp("bad.csv").string() +
                ":6:1: the samples at time 0.1 s are not at the same r as the first time\n"
                "  every time must have the same r grid (resample first)\n");
}

}  // namespace
}  // namespace vibroheap
