#include "vibroheap/core/error.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

namespace vibroheap {

std::string Location::str() const {
  // A file name may hold control characters (a newline, a terminal escape): shown as '?', so a
  // message's location is one line that cannot rewrite the user's terminal.
  std::string s;
  for (const unsigned char c : file) s += c < 0x20 || c == 0x7f ? '?' : char(c);
  if (line > 0) s.append(":").append(std::to_string(line));
  if (line > 0 && column > 0) s.append(":").append(std::to_string(column));
  return s;
}

bool Location::operator<(const Location& other) const {
  return std::tie(file, line, column) < std::tie(other.file, other.line, other.column);
}

std::string Diagnostic::str() const {
  std::string s = "error: ";
  if (!where.file.empty()) s += where.str() + ": ";
  s += message + "\n";
  for (const auto& note : notes) s += "  " + note + "\n";
  return s;
}

std::string Diagnostics::str() const {
  std::vector<const Diagnostic*> sorted;
  for (const auto& d : items_) sorted.push_back(&d);
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const Diagnostic* a, const Diagnostic* b) { return a->where < b->where; });
  std::string s;
  for (const auto* d : sorted) s += d->str();
  return s;
}

ErrorCategory Diagnostics::category() const {
  for (const auto& d : items_)
    if (d.category == ErrorCategory::kUsage) return ErrorCategory::kUsage;
  return items_.empty() ? ErrorCategory::kUsage : items_.front().category;
}

void throw_located(Location where, std::string message, std::vector<std::string> notes, ErrorCategory category) {
  Diagnostics d;
  d.add(Diagnostic{std::move(where), std::move(message), std::move(notes), category});
  throw ConfigError(std::move(d));
}

namespace {
// Optimal-string-alignment distance: transpositions count once, as typos usually are.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}
}  // namespace

std::vector<std::string> closest_names(const std::string& wanted,
                                       const std::vector<std::string>& candidates) {
  const std::size_t limit = std::max<std::size_t>(2, wanted.size() / 3);
  // Closest first; on a tie, the name of the same length (a typo, not a truncation): 'mn' → 'mm'.
  std::vector<std::tuple<std::size_t, std::size_t, std::string>> scored;
  for (const auto& c : candidates) {
    const std::size_t dist = edit_distance(wanted, c);
    const std::size_t length_gap = c.size() > wanted.size() ? c.size() - wanted.size() : wanted.size() - c.size();
    if (dist <= limit) scored.emplace_back(dist, length_gap, c);
  }
  std::sort(scored.begin(), scored.end());
  std::vector<std::string> out;
  for (auto& [dist, gap, name] : scored) out.push_back(name);
  return out;
}

std::string did_you_mean(const std::string& wanted, const std::vector<std::string>& candidates) {
  const auto close = closest_names(wanted, candidates);
  return close.empty() ? "" : "did you mean '" + close.front() + "'?";
}

std::string join(const std::vector<std::string>& items, const std::string& separator) {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i) s += (i ? separator : "") + items[i];
  return s;
}

double available_memory_bytes() {
  // What the kernel could give now without swapping (MemAvailable), not the machine's total: on a
  // machine shared with other runs the total is not there to take.
  if (std::FILE* f = std::fopen("/proc/meminfo", "r")) {
    char line[256];
    double kib = -1;
    while (std::fgets(line, sizeof line, f))
      if (std::sscanf(line, "MemAvailable: %lf kB", &kib) == 1) break;
    std::fclose(f);
    if (kib > 0) return kib * 1024;
  }
  const double page = static_cast<double>(::sysconf(_SC_PAGESIZE)), pages = static_cast<double>(::sysconf(_SC_AVPHYS_PAGES));
  return page > 0 && pages > 0 ? page * pages : 16.0 * (1 << 30);
}

std::string memory_problem(double bytes, const std::string& what) {
  const double available = available_memory_bytes();
  if (std::isfinite(bytes) && bytes <= available) return "";
  char text[256];
  std::snprintf(text, sizeof text, "needs about %.3g GiB for %s; this machine has %.3g GiB available", bytes / (1 << 30), what.c_str(),
                available / (1 << 30));
  return text;
}

}  // namespace vibroheap
