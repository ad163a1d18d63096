#pragma once
// A sequence of surface profiles h(r, t): what every data source — the continuum solver, the DEM,
// LAMMPS, a laser profiler — hands to the one profile-analysis pipeline. SI units inside.

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "vibroheap/core/error.hpp"
#include "vibroheap/core/geometry.hpp"

namespace vibroheap {

struct ProfileSequence {
  Geometry geometry = Geometry::kAxisymmetric;
  std::vector<double> r;      // sample positions, increasing, >= 0 [m]
  std::vector<double> times;  // increasing [s]
  std::vector<double> h;      // row-major [times.size() × r.size()] [m]

  std::size_t frames() const { return times.size(); }
  std::span<const double> frame(std::size_t k) const { return {h.data() + k * r.size(), r.size()}; }
  void add_frame(double t, std::span<const double> profile);
};

// The one validation of every profile source (run files, lab CSVs, solvers, the DEM): at least two
// r positions, r >= 0 and increasing, times increasing, a finite h >= 0 at every sample. Throws
// Error(category) naming `source`, the frame, the sample and the value.
void check_profiles(const ProfileSequence& seq, const std::string& source, ErrorCategory category);

// /profiles/<name>/{time, r, value} of a vibroheap run file (geometry from its attribute), checked.
ProfileSequence read_profiles_hdf5(const std::filesystem::path& file, const std::string& group = "/profiles/h");
// Writes <group>/{time, r, value} with units and the geometry attribute.
class OutputFile;
void write_profiles(OutputFile& out, const std::string& group, const ProfileSequence& seq);

// Lab profile CSV (docs/profile-csv.md). Header lines declare geometry and units:
//   # geometry: axisymmetric          (or planar)
//   # units: time=s, r=mm, h=mm       (time: s | ms; lengths: m | mm | um)
// then either the long form, a header `time,r,h` and one row per sample, or the wide form, a header
// `time,<r1>,<r2>,...` and one row per time. Every problem is a ConfigError with file:line:col.
ProfileSequence read_profiles_csv(const std::filesystem::path& file);
enum class CsvForm { kLong, kWide };
// Writes exactly what read_profiles_csv reads back (SI units, 17 significant digits).
void write_profiles_csv(const ProfileSequence& seq, const std::filesystem::path& file, CsvForm form);

// Either reader, by extension (.h5 / .csv).
ProfileSequence read_profiles(const std::filesystem::path& file, const std::string& group = "/profiles/h");

}  // namespace vibroheap
