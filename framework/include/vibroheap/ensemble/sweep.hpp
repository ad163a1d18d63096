#pragma once
// Ensembles (docs/ensembles.md): a study file's [sweep] table (or --sweep KEY=V1,V2,...) turns one
// study into a list of points, each the same study with some keys set, replicated over seeds.
// Every point is resolved and validated before any runs; each then runs as its own process in
// DIR/points/<index>-<key=value,...>/ (runner.hpp), and `collect` builds the results table, the
// [[ensemble_fits]] and the [[ensemble_figures]] from whatever points exist.

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "vibroheap/config/study_file.hpp"

namespace vibroheap {

class Registry;

struct SweepAxis {
  std::string key;                 // key path, as for --set: excitation.amplitude, fits.0.friction
  std::vector<ConfigNode> values;  // one per step of the axis
  Location where;
};

struct EnsembleSpec {
  enum class Mode { kGrid, kZip };
  Mode mode = Mode::kGrid;
  std::vector<SweepAxis> axes;
  std::int64_t seeds = 0;                 // > 0: every point is run with seed = 1 … seeds
  std::vector<ConfigNode> fits, figures;  // [[ensemble_fits]], [[ensemble_figures]] tables
  Location where;                         // the [sweep] table (or the first --sweep)
  bool sweeps() const { return !axes.empty() || seeds > 0; }
};

struct SweepPoint {
  std::size_t index = 0;
  std::vector<std::pair<std::string, ConfigNode>> values;  // key path → value, axes in order, then seed
  std::string name;                                       // "003-excitation.amplitude=0.05,seed=2"
  // key=value as --set takes it (the value as TOML text that reads back to the same bits).
  std::vector<std::string> assignments() const;
};

// Removes [sweep], [[ensemble_fits]] and [[ensemble_figures]] from the file, so that what is left
// is one plain study (what every point and `resume` see), and returns them with the --sweep
// arguments added (KEY=V1,V2,...; values are TOML, a bare word is a string). Throws ConfigError.
EnsembleSpec take_ensemble(StudyFile& file, const std::vector<std::string>& command_line_sweeps);

// The most points one sweep directory holds: each is a directory, a process and a row of the
// results table. A larger sweep is refused with its size before anything is built.
inline constexpr std::size_t kMostSweepPoints = 100000;

// How many points the sweep has (axes × seeds), without making them. Throws ConfigError for zip
// axes of unequal length or more than kMostSweepPoints points.
std::size_t sweep_point_count(const EnsembleSpec& spec);

// Point `index` (0 ≤ index < sweep_point_count): grid (the first axis varies slowest) or zip, each
// combination replicated over the seeds. Made on demand, so no caller holds every point at once.
SweepPoint sweep_point(const EnsembleSpec& spec, std::size_t index);

// Every point, in order (what `collect` and the tests list).
std::vector<SweepPoint> sweep_points(const EnsembleSpec& spec);

// The study file of one point: the base file with the point's values set, as --set would.
StudyFile point_study(const StudyFile& base, const SweepPoint& point);

// Resolves and builds the points for which `selected(index)` holds (all when it is empty; a shard
// passes its own), one at a time in bounded memory, hands each with its resolved config to `each`,
// and reports every problem at once, each naming the point(s) it occurs in (throws ConfigError).
// Returns the study type.
std::string validate_points(const StudyFile& base, const EnsembleSpec& spec, const Registry& registry,
                            const std::function<bool(std::size_t)>& selected = {},
                            const std::function<void(const SweepPoint&, const ParameterSet&)>& each = {});

}  // namespace vibroheap
