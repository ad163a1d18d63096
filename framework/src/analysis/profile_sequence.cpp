#include "vibroheap/analysis/profile_sequence.hpp"
#include "vibroheap/io/paths.hpp"
#include "vibroheap/core/units.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "vibroheap/core/error.hpp"
#include "vibroheap/io/output_file.hpp"

namespace vibroheap {

namespace {
std::string g17(double x, int digits = 17) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}
}  // namespace

void ProfileSequence::add_frame(double t, std::span<const double> profile) {
  times.push_back(t);
  h.insert(h.end(), profile.begin(), profile.end());
}

void check_profiles(const ProfileSequence& seq, const std::string& source, ErrorCategory category) {
  auto fail = [&](const std::string& what) {
    throw Error(category, source + ": " + what + "\n  profiles must have r >= 0 increasing, times increasing, and a finite h >= 0 at every sample "
                                               "(docs/profile-csv.md)");
  };
  if (seq.r.size() < 2) fail("needs at least two r positions, has " + std::to_string(seq.r.size()));
  if (seq.frames() == 0) fail("has no profiles");
  if (seq.h.size() != seq.frames() * seq.r.size())
    fail("holds " + std::to_string(seq.h.size()) + " heights for " + std::to_string(seq.frames()) + " times × " +
         std::to_string(seq.r.size()) + " positions");
  for (std::size_t i = 0; i < seq.r.size(); ++i) {
    if (!std::isfinite(seq.r[i]) || seq.r[i] < 0) fail("r[" + std::to_string(i) + "] = " + g17(seq.r[i], 6) + " m is not a position >= 0");
    if (i > 0 && !(seq.r[i] > seq.r[i - 1]))
      fail("r must increase: r[" + std::to_string(i) + "] = " + g17(seq.r[i], 6) + " m follows " + g17(seq.r[i - 1], 6) + " m");
  }
  for (std::size_t k = 0; k < seq.frames(); ++k) {
    if (!std::isfinite(seq.times[k])) fail("time[" + std::to_string(k) + "] = " + g17(seq.times[k], 6) + " is not finite");
    if (k > 0 && !(seq.times[k] > seq.times[k - 1]))
      fail("time must increase: time[" + std::to_string(k) + "] = " + g17(seq.times[k], 6) + " s follows " + g17(seq.times[k - 1], 6) + " s");
    for (std::size_t i = 0; i < seq.r.size(); ++i) {
      const double h = seq.frame(k)[i];
      if (!std::isfinite(h) || h < 0)
        fail("h = " + g17(h, 6) + " m at t = " + g17(seq.times[k], 6) + " s, r = " + g17(seq.r[i], 6) + " m (frame " +
             std::to_string(k) + ", sample " + std::to_string(i) + ") is not a height >= 0");
    }
  }
}

ProfileSequence read_profiles_hdf5(const std::filesystem::path& file, const std::string& group) {
  const InputFile in(file);
  if (!in.exists(group + "/value"))
    throw Error(ErrorCategory::kUsage, "'" + file.string() + "' has no " + group +
                                           "/{time, r, value}: not a file with surface profiles");
  ProfileSequence seq;
  std::vector<std::size_t> shape;
  seq.h = in.read_reals(group + "/value", &shape);
  seq.times = in.read_reals(group + "/time");
  seq.r = in.read_reals(group + "/r");
  if (shape.size() != 2 || shape[0] != seq.times.size() || shape[1] != seq.r.size())
    throw Error(ErrorCategory::kIo, "'" + file.string() + "': " + group + "/value is not [time × r]");
  const std::string geometry = in.string_attribute(group, "geometry");
  if (geometry != "planar" && geometry != "axisymmetric")
    throw Error(ErrorCategory::kIo, "'" + file.string() + "': " + group + " has geometry '" + geometry +
                                        "'; expected planar or axisymmetric");
  seq.geometry = geometry == "planar" ? Geometry::kPlanar : Geometry::kAxisymmetric;
  check_profiles(seq, file.string() + ":" + group, ErrorCategory::kUsage);
  return seq;
}

void write_profiles(OutputFile& out, const std::string& group, const ProfileSequence& seq) {
  out.write(group + "/time", std::span<const double>(seq.times), "s");
  out.write(group + "/r", std::span<const double>(seq.r), "m");
  out.write(group + "/value", std::span<const double>(seq.h), "m", {seq.times.size(), seq.r.size()});
  out.set_attribute(group, "geometry", geometry_name(seq.geometry));
}

namespace {


class CsvReader {
 public:
  explicit CsvReader(std::filesystem::path file) : file_(std::move(file)) {}

  [[noreturn]] void fail(int line, int column, const std::string& message, std::vector<std::string> notes = {}) const {
    throw_located(Location{file_.string(), line, column}, message, std::move(notes));
  }

  ProfileSequence read() {
    std::error_code ec;
    if (std::filesystem::exists(file_, ec) && !std::filesystem::is_regular_file(file_, ec)) require_regular_file(file_, "profile file");
    std::ifstream in(file_);
    if (!in) throw_located(Location{file_.string(), 0, 0}, "cannot open profile file", {}, ErrorCategory::kIo);
    ProfileSequence seq;
    bool have_geometry = false, have_units = false, have_header = false, wide = false;
    double time_scale = 1, r_scale = 1, h_scale = 1;
    std::map<double, std::vector<std::pair<double, double>>> long_rows;  // time → (r, h)
    std::vector<double> long_times;  // in file order, to check monotonicity
    std::string text;
    for (int line = 1; std::getline(in, text); ++line) {
      if (!text.empty() && text.back() == '\r') text.pop_back();
      if (text.empty()) continue;
      if (text[0] == '#') {
        const std::string body = trim(text.substr(1));
        if (body.rfind("geometry:", 0) == 0) {
          const std::string g = trim(body.substr(9));
          if (g != "planar" && g != "axisymmetric") {
            std::string msg = "unknown geometry '" + g + "'; expected planar or axisymmetric";
            if (auto hint = did_you_mean(g, {"planar", "axisymmetric"}); !hint.empty()) msg += "; " + hint;
            fail(line, int(text.find(g)) + 1, msg);
          }
          seq.geometry = g == "planar" ? Geometry::kPlanar : Geometry::kAxisymmetric;
          have_geometry = true;
        } else if (body.rfind("units:", 0) == 0) {
          parse_units(body.substr(6), line, text, time_scale, r_scale, h_scale);
          have_units = true;
        }
        continue;
      }
      const std::vector<std::string> cells = split(text);
      if (!have_header) {
        if (!have_geometry) fail(line, 1, "missing '# geometry: planar|axisymmetric' before the column header",
                                 {"a profile file starts with:", "# geometry: axisymmetric", "# units: time=s, r=mm, h=mm"});
        if (!have_units) fail(line, 1, "missing '# units: time=<s|ms>, r=<m|mm|um>, h=<m|mm|um>' before the column header",
                              {"example: # units: time=s, r=mm, h=mm"});
        if (cells.empty() || trim(cells[0]) != "time")
          fail(line, 1, "expected the column header 'time,r,h' (long form) or 'time,<r1>,<r2>,...' (wide form), got '" + text + "'");
        if (cells.size() == 3 && trim(cells[1]) == "r" && trim(cells[2]) == "h") {
          wide = false;
        } else {
          wide = true;
          if (cells.size() < 3) fail(line, 1, "the wide form needs at least two r columns: 'time,<r1>,<r2>,...'");
          for (std::size_t c = 1; c < cells.size(); ++c) {
            const double r = number(cells[c], line, column_of(text, c), "r");
            if (!seq.r.empty() && r * r_scale <= seq.r.back())
              fail(line, column_of(text, c), "r must increase across the header: " + trim(cells[c]) + " follows " + trim(cells[c - 1]));
            seq.r.push_back(r * r_scale);
          }
        }
        have_header = true;
        continue;
      }
      const std::size_t expected = wide ? seq.r.size() + 1 : 3;
      if (cells.size() < expected)
        fail(line, int(text.size()) + 1, "missing column: expected " + std::to_string(expected) + " values, got " +
                                             std::to_string(cells.size()));
      if (cells.size() > expected)
        fail(line, column_of(text, expected), "extra column: expected " + std::to_string(expected) + " values, got " +
                                                  std::to_string(cells.size()));
      const double t = number(cells[0], line, 1, "time") * time_scale;
      if (wide) {
        if (!seq.times.empty() && t <= seq.times.back())
          fail(line, 1, "time must increase from row to row: " + trim(cells[0]) + " follows " + last_time_);
        last_time_ = trim(cells[0]);
        std::vector<double> row;
        for (std::size_t c = 1; c < cells.size(); ++c)
          row.push_back(height(cells[c], line, column_of(text, c)) * h_scale);
        seq.add_frame(t, row);
      } else {
        if (!long_times.empty() && t < long_times.back())
          fail(line, 1, "time must not decrease: " + trim(cells[0]) + " follows " + last_time_);
        last_time_ = trim(cells[0]);
        const double r = number(cells[1], line, column_of(text, 1), "r") * r_scale;
        auto& rows = long_rows[t];
        if (!rows.empty() && r <= rows.back().first)
          fail(line, column_of(text, 1), "r must increase within a time: " + trim(cells[1]) + " follows the previous row");
        rows.emplace_back(r, height(cells[2], line, column_of(text, 2)) * h_scale);
        if (long_times.empty() || long_times.back() != t) {
          long_times.push_back(t);
          first_line_of_time_[t] = line;
        }
      }
    }
    if (!have_header) fail(0, 0, "no column header and no data");
    if (!wide) {
      for (const auto& [t, rows] : long_rows) {
        std::vector<double> r, profile;
        for (const auto& [x, y] : rows) {
          r.push_back(x);
          profile.push_back(y);
        }
        if (seq.r.empty()) seq.r = r;
        if (r != seq.r)
          fail(first_line_of_time_[t], 1, "the samples at time " + g17(t, 6) + " s are not at the same r as the first time",
               {"every time must have the same r grid (resample first)"});
        seq.add_frame(t, profile);
      }
    }
    if (seq.frames() == 0) fail(0, 0, "no data rows");
    if (seq.r.size() < 2) fail(0, 0, "needs at least two r positions");
    check_profiles(seq, file_.string(), ErrorCategory::kUsage);  // what no single cell shows (r < 0)
    return seq;
  }

 private:
  static std::string trim(const std::string& s) {
    const auto a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
    return a == std::string::npos ? "" : s.substr(a, b - a + 1);
  }
  static std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    for (std::string cell; std::getline(ss, cell, ',');) out.push_back(cell);
    if (!s.empty() && s.back() == ',') out.emplace_back();
    return out;
  }
  static int column_of(const std::string& line, std::size_t cell) {
    std::size_t pos = 0;
    for (std::size_t c = 0; c < cell && pos != std::string::npos; ++c) pos = line.find(',', pos) + 1;
    return pos == std::string::npos ? 1 : int(pos) + 1;
  }
  double number(const std::string& cell, int line, int column, const char* what) const {
    const std::string s = trim(cell);
    if (s.empty() || s == "nan" || s == "NaN" || s == "NA")
      fail(line, column, std::string("missing value for ") + what, {"every cell must hold a number"});
    char* end = nullptr;
    errno = 0;
    const double x = std::strtod(s.c_str(), &end);
    if (*end != '\0' || errno == ERANGE || !std::isfinite(x))
      fail(line, column, std::string("bad number '") + s + "' for " + what);
    return x;
  }
  double height(const std::string& cell, int line, int column) const {
    const double x = number(cell, line, column, "h");
    if (x < 0) fail(line, column, "negative height " + trim(cell) + ": h is measured from the plate (z = 0)");
    return x;
  }
  void parse_units(const std::string& spec, int line, const std::string& text, double& ts, double& rs, double& hs) const {
    bool t = false, r = false, hh = false;
    std::stringstream ss(spec);
    for (std::string item; std::getline(ss, item, ',');) {
      item = trim(item);
      const auto eq = item.find('=');
      if (eq == std::string::npos) fail(line, int(text.find(item)) + 1, "expected name=unit in '# units:', got '" + item + "'");
      const std::string name = trim(item.substr(0, eq)), unit = trim(item.substr(eq + 1));
      const bool is_time = name == "time";
      if (!is_time && name != "r" && name != "h")
        fail(line, int(text.find(item)) + 1, "unknown column '" + name + "' in '# units:'; expected time, r, h");
      // The vocabulary's units of time (for `time`) or of length (for r and h).
      const std::string dimension = is_time ? "s" : "m";
      const Unit* u = find_unit(unit);
      if (!u || !u->si || u->si_name != dimension) {
        std::vector<std::string> valid;
        for (const Unit& known : unit_table())
          if (known.si && known.si_name == dimension) valid.push_back(known.name);
        std::string msg = "unknown unit '" + unit + "' for " + name + "; valid: " + join(valid);
        if (auto hint = did_you_mean(unit, valid); !hint.empty()) msg += "; " + hint;
        fail(line, int(text.find(item)) + int(eq) + 2, msg);
      }
      (is_time ? ts : name == "r" ? rs : hs) = *u->si;
      (is_time ? t : name == "r" ? r : hh) = true;
    }
    if (!t || !r || !hh) fail(line, 1, "'# units:' must name time, r and h, e.g. '# units: time=s, r=mm, h=mm'");
  }

  std::filesystem::path file_;
  std::string last_time_;
  std::map<double, int> first_line_of_time_;
};

}  // namespace

ProfileSequence read_profiles_csv(const std::filesystem::path& file) { return CsvReader(file).read(); }

void write_profiles_csv(const ProfileSequence& seq, const std::filesystem::path& file, CsvForm form) {
  std::string out = "# vibroheap surface profiles\n# geometry: " + geometry_name(seq.geometry) + "\n# units: time=s, r=m, h=m\n";
  if (form == CsvForm::kLong) {
    out += "time,r,h\n";
    for (std::size_t k = 0; k < seq.frames(); ++k)
      for (std::size_t i = 0; i < seq.r.size(); ++i)
        out += g17(seq.times[k]) + "," + g17(seq.r[i]) + "," + g17(seq.frame(k)[i]) + "\n";
  } else {
    out += "time";
    for (double r : seq.r) out += "," + g17(r);
    out += "\n";
    for (std::size_t k = 0; k < seq.frames(); ++k) {
      out += g17(seq.times[k]);
      for (double x : seq.frame(k)) out += "," + g17(x);
      out += "\n";
    }
  }
  write_file_atomically(file, out);
}

ProfileSequence read_profiles(const std::filesystem::path& file, const std::string& group) {
  if (file.extension() == ".csv") return read_profiles_csv(file);
  return read_profiles_hdf5(file, group);
}

}  // namespace vibroheap
