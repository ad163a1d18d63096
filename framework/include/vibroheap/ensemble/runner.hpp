#pragma once
// Running an ensemble (docs/ensembles.md): every point of a sweep as its own `vibroheap run`
// process in DIR/points/<name>/, --jobs at a time, finished points skipped and interrupted DEM
// points resumed from their checkpoints when the same command runs again; --shard I/N runs the
// points whose index is I modulo N, for batch systems. `collect` then writes DIR/ensemble.h5,
// DIR/ensemble.csv, the ensemble fits and figures from whatever points exist.

#include <filesystem>
#include <string>
#include <vector>

#include "vibroheap/ensemble/sweep.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {

class Registry;

struct SweepOptions {
  std::filesystem::path out_dir;
  std::string study_path;               // as given; points run it from the same working directory
  std::vector<std::string> overrides;   // --set of the command: every point gets them first
  std::vector<std::string> sweeps;      // --sweep of the command (recorded for `collect`)
  int jobs = 0;                         // points at once; 0: one per core (at most one per point)
  std::size_t shard = 0, shards = 1;
  int threads = 0;                      // most threads per point; 0: the cores divided by the jobs
  bool quiet = false, plot = true, overwrite = false;
  EngineOptions engine;                 // --engine, --np, --launcher: every point runs on it
  std::filesystem::path executable;     // the `vibroheap` that runs the points (empty: this process's own image;
                                        // Python's sweeps name the CLI)
};

// The fingerprint of a point's resolved parameters (ParameterSet::to_json) and engine: a point's
// results are reused (a rerun skips it, `collect` takes it) only when the fingerprint of its run
// file equals the one the sweep gives the point.
std::string point_fingerprint(const std::string& config_json, const std::string& engine);
// The same of a run file, from its /parameters@config and /engine (Error when it has none);
// `config_json` receives the recorded parameters.
std::string run_file_fingerprint(const std::filesystem::path& run_file, std::string* config_json = nullptr);
// The keys in which two resolved configs differ ("key = A here, B there; ..."; "" when none).
std::string parameter_differences(const std::string& expected_json, const std::string& found_json);

// Validates every point, runs those of the shard that are not finished and, for an unsharded
// sweep, collects. Returns the exit code: 0 when every point of the shard finished.
// True when a point's run.h5 records a fit that failed (/fits attribute `failed`): its measurements
// are there, but the point is not finished.
bool run_has_failed_fit(const std::filesystem::path& run_file);

int run_sweep(const StudyFile& base, const EnsembleSpec& spec, const SweepOptions& options, const Registry& registry);

// DIR/ensemble.h5 (/results/<column>, /fits/<label>/<model>, figure data) and DIR/ensemble.csv from
// the points in DIR/points that finished; the figures under DIR/figures. Returns the files written.
std::vector<std::filesystem::path> collect_ensemble(const std::filesystem::path& dir, const Registry& registry, bool quiet,
                                                    bool plot);

}  // namespace vibroheap
