#pragma once
// Errors and diagnostics shared by every part of vibroheap.
//
// Every failure a user can cause is an `Error` carrying a category; the CLI maps the category to a
// documented exit code (docs/errors.md), so scripts can tell a typo from an unstable run.

#include <stdexcept>
#include <string>
#include <vector>

namespace vibroheap {

enum class ErrorCategory {
  kUsage = 2,      // bad command line, study file or parameter value
  kPhysics = 3,    // a valid file asking for something physically unsound (dt too large, S >= mu)
  kRuntime = 4,    // the run itself failed (non-finite values, solver did not converge)
  kIo = 5,         // a file could not be read or written
  kInterrupted = 130,  // SIGINT (128 + 2): partial outputs removed
  kTerminated = 143,   // SIGTERM (128 + 15): the same, for batch systems and `kill`
};

// Where a value came from: a study file position or a command-line override.
struct Location {
  std::string file;  // path as given, or "--set key=value"
  int line = 0;      // 1-based; 0 when the origin has no lines
  int column = 0;    // 1-based; 0 when unknown
  std::string str() const;
  bool operator<(const Location& other) const;
};

struct Diagnostic {
  Location where;
  std::string message;             // first line, after "error: file:line:col: "
  std::vector<std::string> notes;  // indented continuation lines (plugin, valid names, hint)
  ErrorCategory category = ErrorCategory::kUsage;
  std::string str() const;
};

// Collects every problem of a study file so that all of them are reported at once.
class Diagnostics {
 public:
  void add(Diagnostic d) { items_.push_back(std::move(d)); }
  bool empty() const { return items_.empty(); }
  const std::vector<Diagnostic>& items() const { return items_; }
  // Sorted by file position; one "error: ..." block per diagnostic.
  std::string str() const;
  // The most severe category present (physics outranks usage: the file itself was fine).
  ErrorCategory category() const;

 private:
  std::vector<Diagnostic> items_;
};

class Error : public std::runtime_error {
 public:
  Error(ErrorCategory category, const std::string& what)
      : std::runtime_error(what), category_(category) {}
  ErrorCategory category() const { return category_; }

 private:
  ErrorCategory category_;
};

// A study-level failure with one or more located diagnostics.
class ConfigError : public Error {
 public:
  explicit ConfigError(Diagnostics diagnostics)
      : Error(diagnostics.category(), diagnostics.str()), diagnostics_(std::move(diagnostics)) {}
  const Diagnostics& diagnostics() const { return diagnostics_; }

 private:
  Diagnostics diagnostics_;
};

// Throws a ConfigError with one diagnostic at `where` (data files: file:line:col of the bad cell).
[[noreturn]] void throw_located(Location where, std::string message, std::vector<std::string> notes = {},
                                ErrorCategory category = ErrorCategory::kUsage);

// Names closest to `wanted` by edit distance, best first; empty when nothing is plausibly meant.
std::vector<std::string> closest_names(const std::string& wanted,
                                       const std::vector<std::string>& candidates);
// "did you mean 'x'?" or "" when no candidate is close.
std::string did_you_mean(const std::string& wanted, const std::vector<std::string>& candidates);
std::string join(const std::vector<std::string>& items, const std::string& separator = ", ");

// Sizes that imply more memory than the machine has are refused before anything is allocated (a
// `radius = 1e308` would otherwise end in bad_alloc after minutes), and so are sizes a file claims
// (a damaged or hostile HDF5 header). Returns "" when `bytes` fits in the memory available now
// (MemAvailable), else "needs about X GiB for <what>; this machine has Y GiB available".
std::string memory_problem(double bytes, const std::string& what);
double available_memory_bytes();

}  // namespace vibroheap
