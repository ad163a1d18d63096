// profile_file — a measured or computed profile read from a CSV file (r, h) or from a vibroheap
// run file (/profiles/h at a chosen time), interpolated linearly onto the grid.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "vibroheap/continuum/initial_profile.hpp"
#include "vibroheap/io/paths.hpp"
#include "vibroheap/core/registry.hpp"
#include "vibroheap/analysis/profile_sequence.hpp"
#include "vibroheap/io/output_file.hpp"

namespace vibroheap {
namespace {

class TabulatedProfile final : public InitialProfile {
 public:
  TabulatedProfile(std::vector<double> r, std::vector<double> h) : r_(std::move(r)), h_(std::move(h)) {}
  double height(double r, const ProfileFrame&) const override {
    r = std::abs(r);
    if (r <= r_.front()) return h_.front();
    if (r >= r_.back()) return h_.back();
    const auto it = std::upper_bound(r_.begin(), r_.end(), r);
    const std::size_t j = static_cast<std::size_t>(it - r_.begin());
    const double w = (r - r_[j - 1]) / (r_[j] - r_[j - 1]);
    return (1 - w) * h_[j - 1] + w * h_[j];
  }

 private:
  std::vector<double> r_, h_;
};

[[noreturn]] void fail(const std::string& file, int line, int column, const std::string& message,
                       std::vector<std::string> notes = {}) {
  throw_located(Location{file, line, column}, message, std::move(notes));
}

// Two columns r, h (a header line of names is skipped), lengths in `unit_scale` metres.
std::unique_ptr<InitialProfile> read_csv(const std::string& path, double unit_scale) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec)) require_regular_file(path, "profile file");
  std::ifstream in(path);
  if (!in) fail(path, 0, 0, "cannot open profile file", {"hint: paths are relative to the directory vibroheap runs in"});
  std::vector<double> r, h;
  std::string line, previous_r;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream cells(line);
    std::string a, b;
    std::getline(cells, a, ',');
    std::getline(cells, b, ',');
    char* end_a = nullptr;
    char* end_b = nullptr;
    const double x = std::strtod(a.c_str(), &end_a), y = std::strtod(b.c_str(), &end_b);
    const bool numbers = !a.empty() && !b.empty() && *end_a == '\0' && (*end_b == '\0' || *end_b == '\r');
    if (!numbers) {
      if (r.empty() && h.empty() && number == 1) continue;  // the header
      fail(path, number, 1, "expected two numbers 'r,h', got '" + line + "'");
    }
    if (!std::isfinite(x) || !std::isfinite(y) || y < 0)
      fail(path, number, 1, "r and h must be finite and h >= 0, got '" + line + "'");
    if (!r.empty() && x * unit_scale <= r.back())
      fail(path, number, 1, "r must increase from row to row: " + a + " follows " + previous_r);
    previous_r = a;
    r.push_back(x * unit_scale);
    h.push_back(y * unit_scale);
  }
  if (r.size() < 2) fail(path, 0, 0, "needs at least two rows 'r,h'");
  return std::make_unique<TabulatedProfile>(std::move(r), std::move(h));
}

std::unique_ptr<InitialProfile> read_run(const std::string& path, const ParameterSet& p) {
  const std::string g = p.text("group");
  {
    const InputFile in(path);
    if (!in.exists(g + "/value") || !in.exists(g + "/r") || !in.exists(g + "/time")) {
      std::vector<std::string> there;
      if (in.exists("/profiles"))
        for (const auto& name : in.members("/profiles")) there.push_back("/profiles/" + name);
      fail(path, 0, 0, "has no profile sequence " + g + " ({time, r, value})",
           {there.empty() ? "this run wrote no profiles" : "profiles in this file: " + join(there)});
    }
  }
  // The one reader of profile sequences, with its checks (r >= 0 increasing, times increasing,
  // finite h >= 0): a run file from someone else is data like a CSV.
  const ProfileSequence seq = read_profiles_hdf5(path, g);
  std::size_t row = seq.frames() - 1;
  if (p.has("time")) {
    const double t = p.real("time");
    row = 0;
    for (std::size_t i = 1; i < seq.frames(); ++i)
      if (std::abs(seq.times[i] - t) < std::abs(seq.times[row] - t)) row = i;
  }
  const auto frame = seq.frame(row);
  return std::make_unique<TabulatedProfile>(seq.r, std::vector<double>(frame.begin(), frame.end()));
}

}  // namespace

VIBROHEAP_PLUGIN(initial_profile, profile_file) {
  Schema s;
  s.text("file", "a CSV file of rows r,h, or a vibroheap run file (.h5) whose /profiles/h is read (relative to the study file)");
  s.real("unit", "mm", "length unit of a CSV file's columns, in mm (1: millimetres, 1000: metres)").defaults(1.0).greater_than(0);
  s.real("time", "s", "for a run file: the saved profile closest to this time (unset: the last)").unset_by_default();
  s.text("group", "for a run file: the profile sequence to read, e.g. /profiles/h_ndt_shear_band of a continuum run or "
                  "/profiles/h of a DEM run").defaults(std::string("/profiles/h"));
  registry.add<InitialProfile>(
      PluginInfo{.name = "profile_file",
                 .summary = "a profile read from a CSV (r,h) or a run file's /profiles/h, linearly interpolated",
                 .doc = "CSV: one row 'r,h' per point, r increasing, an optional header line, '#' comments; lengths in\n"
                        "`unit` mm. Run file (.h5): the profile sequence `group` (default /profiles/h) at the saved time closest to `time`. Outside the table the\n"
                        "end values continue.",
                 .source_file = __FILE__,
                 .parameters = std::move(s)},
      Factory<InitialProfile>([](const ParameterSet& p, const PluginContext&) -> std::unique_ptr<InitialProfile> {
        const std::string file = study_relative_path(p, "file");
        if (file.size() > 3 && file.substr(file.size() - 3) == ".h5") return read_run(file, p);
        return read_csv(file, p.si("unit"));
      }));
}

}  // namespace vibroheap
