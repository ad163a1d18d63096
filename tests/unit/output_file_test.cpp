// Requirement (issue 2, docs/architecture.md "Output"): the HDF5 writer puts a `unit` on every dataset, writes H5MD
// time series, and never leaves a file that looks complete unless commit() ran.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "vibroheap/core/error.hpp"
#include "vibroheap/io/output_file.hpp"

namespace vibroheap {
namespace {

std::filesystem::path temp_dir() {
  auto p = std::filesystem::temp_directory_path() / ("vibroheap_io_" + std::to_string(::getpid()));
  std::filesystem::create_directories(p);
  return p;
}

TEST(OutputFile, UncommittedFileLeavesNothingBehind) {
  const auto path = temp_dir() / "uncommitted.h5";
  {
    OutputFile out(path);
    const double x[3] = {1, 2, 3};
    out.write("/a/b", std::span<const double>(x), "m");
    EXPECT_TRUE(std::filesystem::exists(path.string() + ".partial"));
    EXPECT_FALSE(std::filesystem::exists(path));
  }  // e.g. an exception unwinding a failed run
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".partial"));
}

TEST(OutputFile, CommittedFileHoldsSeriesWithUnitsAndRoundTrips) {
  const auto path = temp_dir() / "committed.h5";
  {
    OutputFile out(path);
    const std::vector<double> t{0, 0.5, 1.0}, v{1, 2, 3, 4, 5, 6};
    out.write_series("/observables/thing", t, v, "m/s", {2});
    out.set_attribute("/parameters", "config", std::string("{\"type\": \"x\"}"));
    out.commit();
  }
  ASSERT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".partial"));
  InputFile in(path);
  std::vector<std::size_t> shape;
  EXPECT_EQ(in.read_reals("/observables/thing/value", &shape), (std::vector<double>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(shape, (std::vector<std::size_t>{3, 2}));
  EXPECT_EQ(in.read_reals("/observables/thing/step"), (std::vector<double>{0, 1, 2}));
  EXPECT_EQ(in.string_attribute("/observables/thing/value", "unit"), "m/s");
  EXPECT_EQ(in.string_attribute("/observables/thing/time", "unit"), "s");
  EXPECT_EQ(in.string_attribute("/observables/thing/step", "unit"), "1");
  EXPECT_EQ(in.string_attribute("/parameters", "config"), "{\"type\": \"x\"}");
  EXPECT_EQ(in.string_attribute("/h5md/creator", "name"), "vibroheap");
  EXPECT_TRUE(in.exists("/observables/thing/time"));
  EXPECT_FALSE(in.exists("/observables/other/time"));
}

TEST(OutputFile, ShapeMismatchIsAnIoError) {
  OutputFile out(temp_dir() / "mismatch.h5");
  const double x[3] = {1, 2, 3};
  try {
    out.write("/x", std::span<const double>(x), "m", {2, 2});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::kIo);
  }
}

}  // namespace
}  // namespace vibroheap
