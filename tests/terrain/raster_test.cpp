// Requirement (issue 40): elevation grids in and out. An ESRI ASCII grid read, written and read
// again is the same grid to the bit (values, nodata cells, georeference, projection), whether it is
// corner or centre registered; a malformed file is refused with its file:line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "vibroheap/core/error.hpp"
#include "vibroheap/terrain/raster.hpp"

namespace vibroheap {
namespace {

namespace fs = std::filesystem;

class RasterFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vibroheap_raster_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write_text(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }
  std::string read_text(const std::string& name) {
    std::ifstream in(dir_ / name);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  fs::path dir_;
};

TEST_F(RasterFiles, AnEsriGridReadWrittenAndReadAgainIsTheSameToTheBit) {
  for (bool centre : {false, true}) {
    Raster r;
    r.nx = 13;
    r.ny = 7;
    r.dx = r.dy = centre ? 0.25 : 0.1;
    r.x0 = 512345.123456789;
    r.y0 = -4178901.5;
    r.centre_registered = centre;
    r.nodata = -9999;
    r.projection = "PROJCS[\"WGS 84 / UTM zone 33N\"]";
    std::mt19937_64 rng(40);
    std::uniform_real_distribution<double> u(-1e3, 1e3);
    for (int k = 0; k < r.nx * r.ny; ++k) {
      r.z.push_back(u(rng) / 3.0);
      r.valid.push_back(k % 11 != 5);
    }
    write_esri_ascii(dir_ / "a.asc", r);
    const Raster back = read_esri_ascii(dir_ / "a.asc");
    EXPECT_EQ(back.nx, r.nx);
    EXPECT_EQ(back.ny, r.ny);
    EXPECT_EQ(back.x0, r.x0);
    EXPECT_EQ(back.y0, r.y0);
    EXPECT_EQ(back.dx, r.dx);
    EXPECT_EQ(back.centre_registered, centre);
    EXPECT_EQ(back.projection, r.projection);
    ASSERT_EQ(back.valid, r.valid);
    for (std::size_t c = 0; c < r.z.size(); ++c)
      if (r.valid[c]) {
        EXPECT_EQ(back.z[c], r.z[c]) << c;
      }
    write_esri_ascii(dir_ / "b.asc", back);
    EXPECT_EQ(read_text("a.asc"), read_text("b.asc"));
  }
}

TEST_F(RasterFiles, ANetcdfGridReadWrittenAndReadAgainIsTheSameToTheBit) {
  Raster r;
  r.nx = 9;
  r.ny = 6;
  r.dx = r.dy = 0.5;
  r.x0 = 300000.25;
  r.y0 = 4500000.75;
  r.unit = "m";
  r.projection = "PROJCS[\"WGS 84 / UTM zone 54N\"]";
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> u(0, 100);
  for (int k = 0; k < r.nx * r.ny; ++k) {
    r.z.push_back(u(rng) / 7.0);
    r.valid.push_back(k % 7 != 3);
  }
  write_netcdf(dir_ / "a.nc", r);
  const Raster first = read_netcdf(dir_ / "a.nc");
  EXPECT_EQ(first.nx, r.nx);
  EXPECT_EQ(first.ny, r.ny);
  EXPECT_EQ(first.dx, r.dx);
  EXPECT_EQ(first.corner_x(), r.x0);
  EXPECT_EQ(first.corner_y(), r.y0);
  EXPECT_EQ(first.projection, r.projection);
  ASSERT_EQ(first.valid, r.valid);
  for (std::size_t c = 0; c < r.z.size(); ++c) {
    if (r.valid[c]) {
      EXPECT_EQ(first.z[c], r.z[c]) << c;
    }
  }
  write_netcdf(dir_ / "b.nc", first);
  const Raster second = read_netcdf(dir_ / "b.nc");
  EXPECT_EQ(second.x_centres, first.x_centres);
  EXPECT_EQ(second.y_centres, first.y_centres);
  EXPECT_EQ(second.x0, first.x0);
  EXPECT_EQ(second.dy, first.dy);
  EXPECT_EQ(second.valid, first.valid);
  for (std::size_t c = 0; c < r.z.size(); ++c) {
    if (first.valid[c]) {
      EXPECT_EQ(second.z[c], first.z[c]) << c;
    }
  }
  // An ESRI grid written as netCDF and back keeps its values.
  write_text("g.asc", "ncols 2\nnrows 3\nxllcorner 10\nyllcorner 20\ncellsize 5\nNODATA_value -1\n1 2\n3 -1\n5 6\n");
  write_netcdf(dir_ / "g.nc", read_esri_ascii(dir_ / "g.asc"));
  const Raster g = read_netcdf(dir_ / "g.nc");
  EXPECT_EQ(g.z[0], 5.0);
  EXPECT_EQ(g.valid[3], 0);
  EXPECT_EQ(g.corner_x(), 10.0);
  EXPECT_THROW(read_netcdf(dir_ / "g.nc", "no_such_variable"), Error);
}

TEST_F(RasterFiles, RowZeroIsTheSouthernmostRowOfTheFile) {
  write_text("g.asc", "ncols 2\nnrows 3\nxllcorner 10\nyllcorner 20\ncellsize 5\nNODATA_value -1\n1 2\n3 -1\n5 6\n");
  const Raster r = read_esri_ascii(dir_ / "g.asc");
  EXPECT_EQ(r.z[0], 5.0);  // (x 10–15, y 20–25): the last line of the file
  EXPECT_EQ(r.z[5], 2.0);  // the north-east cell: the first line
  EXPECT_EQ(r.valid[3], 0);
  EXPECT_EQ(r.corner_x(), 10.0);
}

TEST_F(RasterFiles, AMalformedGridIsRefusedWithItsLine) {
  write_text("short.asc", "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3\n");
  try {
    read_esri_ascii(dir_ / "short.asc");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("3 values for 2 × 2 cells"), std::string::npos) << e.what();
  }
  write_text("word.asc", "ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 x2\n");
  try {
    read_esri_ascii(dir_ / "word.asc");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("word.asc:6"), std::string::npos) << e.what();
    EXPECT_EQ(e.category(), ErrorCategory::kUsage);
  }
  write_text("huge.asc", "ncols 1000000\nnrows 1000000\nxllcorner 0\nyllcorner 0\ncellsize 1\n");
  EXPECT_THROW(read_esri_ascii(dir_ / "huge.asc"), Error);
  EXPECT_THROW(read_esri_ascii(dir_ / "missing.asc"), Error);
}

}  // namespace
}  // namespace vibroheap
