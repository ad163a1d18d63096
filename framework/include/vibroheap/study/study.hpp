#pragma once
// Studies: a study file's root plugin. One config file, one command, one HDF5 file, figures.

#include <map>
#include <optional>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "vibroheap/analysis/depth_profiles.hpp"
#include "vibroheap/analysis/profile_sequence.hpp"
#include "vibroheap/config/study_file.hpp"
#include "vibroheap/core/parameters.hpp"
#include "vibroheap/core/progress.hpp"
#include "vibroheap/io/output_file.hpp"
#include "vibroheap/study/figure.hpp"

namespace vibroheap {

class Registry;
struct FitData;
struct FitResult;

// One headline number of a run (/summary): what a study README quotes, and what `vibroheap
// summary DIR` prints. σ and the thesis's value are NaN where there is none.
struct SummaryEntry {
  std::string name;         // "fits/h_ndt/ndt/efficiency", "h_ndt/final_centre_height"
  double value = 0;
  double sigma = 0;         // 1σ, NaN for none
  std::string unit;         // the unit the value is in (the field's: mm, mm/s, 1, ...)
  double thesis = 0;        // the thesis's value, NaN where it gives none
  std::string description;  // what it is, with the thesis equation or figure
};

// Which engine runs a study's grains (docs/lammps.md): vibroheap's own, or LAMMPS through an
// exported deck; and the two LAMMPS verbs that do not run a whole study.
struct EngineOptions {
  std::string name = "vibroheap";  // --engine: vibroheap or lammps
  std::string launcher;            // --launcher: "mpirun", "srun", ... (empty: lmp itself, or mpirun for --np > 1)
  int ranks = 1;                   // --np
  bool export_only = false;        // `vibroheap export lammps`: write the deck and data file, run nothing
  std::vector<std::filesystem::path> import_dumps;  // `vibroheap import lammps`: frames to measure
  std::int64_t import_base_type = 2;                // their base grains' atom type
  double import_dt = 0;                             // their time step [√(d/g)] where dumps carry no ITEM: TIME
};

struct RunContext {
  const ParameterSet& config;  // the study's resolved root table
  const Registry& registry;
  std::uint64_t seed;
  OutputFile& out;
  Progress& progress;
  std::vector<Figure> figures;  // drawn after the file is committed
  std::vector<std::pair<std::string, ProfileSequence>> profiles;  // published, for the [analysis]
  std::vector<std::pair<std::string, DepthProfiles>> depth_profiles = {};  // published, for the shear-band stage
  std::map<std::string, ParameterSet> profile_laws = {};  // label → the transport law that made those profiles (fits link it)
  std::filesystem::path out_dir = {};       // the run directory (checkpoints live here)
  const StudyFile* study_file = nullptr;    // what `resume` needs to rebuild the study
  bool resume = false;                      // continue from out_dir's checkpoint (`vibroheap resume`)
  int threads = 0;                          // --threads: the team size asked for (0: the study's own choice)
  EngineOptions engine = {};                // --engine, export lammps, import lammps
  std::vector<SummaryEntry> summary = {};   // headline numbers, written to /summary with the fits'
  // Files that describe the run file (run.xdmf), name → text: written into out_dir only once the
  // run file is committed, so none ever points at a run file an interruption removed.
  std::vector<std::pair<std::string, std::string>> companion_files = {};

  // Writes /profiles/<label>/{time, r, value} and hands the sequence to the study's [analysis].
  void publish_profiles(const std::string& label, ProfileSequence seq);
  // Hands v_t(z′), φ(z′) below the surface of profile sequence `label` to the shear-band stage
  // (study/shear_band.hpp), run after the [analysis] of that sequence.
  void publish_depth_profiles(const std::string& label, DepthProfiles depth);
  // A headline number for /summary (sigma, thesis: NaN when there is none).
  void summarize(std::string name, double value, double sigma, std::string unit, double thesis, std::string description);
};

class Study {
 public:
  static constexpr PluginKind kKind = PluginKind::kStudy;
  virtual ~Study() = default;
  virtual void run(RunContext& ctx) = 0;
  // Engines other than vibroheap's own that the study can hand its run to (docs/lammps.md).
  virtual std::vector<std::string> engines() const { return {"vibroheap"}; }
};

// The schema every study starts from: the run's master `seed`, an optional `[analysis]` table run
// on every profile sequence the study publishes, and optional `[[fits]]` run on every analysis.
Schema study_schema();

struct RunOptions {
  std::filesystem::path out_dir;
  bool quiet = false;
  bool plot = true;
  bool resume = false;  // continue a checkpointed run in out_dir
  bool overwrite = false;  // discard an unfinished (resumable) run in out_dir
  int threads = 0;         // --threads, handed to the engine (0: the study's `threads` key, else all cores)
  EngineOptions engine = {};
  bool directory_locked = false;  // the sweep that started this point holds out_dir's lock (run/resume --point)
  ProgressObserver progress = {};  // progress as data (Python's callback or bar) instead of the stderr line
};

// Before a run writes into `out_dir`: an unfinished checkpointed run there is never discarded
// silently (Error kUsage naming `vibroheap resume` and --overwrite, unless options.overwrite); a
// finished result there is replaced, and a note says so.
void prepare_out_dir(const RunOptions& options);

struct RunResult {
  std::filesystem::path data_file;
  std::vector<std::filesystem::path> figures;
};

// Resolves and checks the whole study, then runs it: writes `<out_dir>/run.h5` (atomically, with
// /parameters provenance) and draws its figures into `<out_dir>/figures/`.
RunResult run_study(const StudyFile& file, const Registry& registry, const RunOptions& options);
// `vibroheap resume DIR [--until T]`: the study a checkpointed run in `dir` was started with (its
// text and --set assignments, kept in DIR/checkpoint.h5), lengthened to vibration_time = T when
// `until` is given; run it with RunOptions::resume. Error kIo without a checkpoint, kUsage for a T
// the run already covers.
StudyFile checkpointed_study(const std::filesystem::path& dir, std::optional<double> until, const Registry& registry);
// `vibroheap export lammps`: builds the study and writes its LAMMPS deck and data file into
// options.out_dir (nothing is run); refuses a study or plugin that LAMMPS cannot express.
void export_study(const StudyFile& file, const Registry& registry, RunOptions options);
// Resolves the study and builds it (factories run their physics checks) without running it.
ParameterSet validate_study(const StudyFile& file, const Registry& registry);

// `vibroheap analyze`: runs an analysis on the profiles in `<file>` (a run file's `group`, or a
// profile CSV) and writes `<out_dir>/run.h5` (the profiles, /analysis, provenance) and figures.
RunResult analyze_file(const std::filesystem::path& file, const std::string& group, const ParameterSet& analysis,
                       const Registry& registry, const RunOptions& options);

// `vibroheap fit`: runs fitting models on a data table (a run file's /analysis/<label>, or a CSV)
// and writes `<out_dir>/run.h5` (/fits, provenance) and figures.
RunResult fit_file(const std::filesystem::path& file, const std::string& label, const std::vector<ParameterSet>& models,
                   const Registry& registry, const RunOptions& options);

// Draws the figures described in `<dir>/<file_name>` into `<dir>/figures/` by up to `jobs` processes
// (0: every core this process may use); returns the PNG paths.
std::vector<std::filesystem::path> plot_run(const std::filesystem::path& dir, bool quiet, int jobs = 0,
                                            const std::string& file_name = "run.h5");

// `vibroheap export csv`: one group of a run file (a fit, a profile sequence, a time series, an
// analysis, or any group of 1-D datasets) as CSV with a `# units:` line; returns the rows written.
std::size_t export_csv(const std::filesystem::path& file, const std::string& group, const std::filesystem::path& out);

// /summary/{name, value, sigma, unit, thesis, description}, one entry per index; and back.
void write_summary(OutputFile& out, const std::vector<SummaryEntry>& entries);
std::vector<SummaryEntry> read_summary(const std::filesystem::path& file);
// A fit's parameters as summary entries fits/<label>/<model>/<parameter> (the free ones with σ).
void summarize_fit(std::vector<SummaryEntry>& summary, const std::string& key, const FitResult& fit);

// Each fitting model on one table: /fits/<label>/<model> (a repeated model gets _1, _2, ...),
// its table printed and a figure of data and fit added to `figures`; returns the results in order.
std::vector<FitResult> run_fits(const std::vector<ParameterSet>& models, const FitData& data, const std::string& label,
                                const Registry& registry, OutputFile& out, std::vector<Figure>& figures,
                                std::vector<SummaryEntry>* summary = nullptr);

}  // namespace vibroheap
