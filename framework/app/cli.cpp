// vibroheap — the command-line interface. Exit codes: docs/errors.md.
//
// run_cli is the whole program; main.cpp only calls it, so that the fuzz runner (tests/fuzz) can
// run thousands of command lines in forked copies of one loaded process.

#include <CLI/CLI.hpp>
#include <cmath>
#include <type_traits>
#include <variant>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <new>
#include <optional>
#include <iostream>
#include <sstream>

#include "vibroheap/app/cli.hpp"
#include "vibroheap/io/paths.hpp"
#include "vibroheap/app/plugins.hpp"
#include "vibroheap/config/study_file.hpp"
#include "vibroheap/core/json.hpp"
#include "vibroheap/core/progress.hpp"
#include "vibroheap/core/units.hpp"
#include "vibroheap/core/version.hpp"
#include "vibroheap/dem/lammps.hpp"
#include "vibroheap/ensemble/runner.hpp"
#include "vibroheap/io/output_file.hpp"
#include "vibroheap/study/study.hpp"

using namespace vibroheap;

namespace {

std::string pad(std::string s, std::size_t width) {
  // Pad by displayed characters, not bytes: docs are full of Γ, μ, ż.
  std::size_t shown = 0;
  for (unsigned char c : s) shown += (c & 0xC0) != 0x80;
  if (shown < width) s.append(width - shown, ' ');
  return s;
}

PluginKind kind_or_throw(const std::string& kind_text) {
  if (auto k = parse_kind(kind_text)) return *k;
  std::vector<std::string> names;
  for (PluginKind k : kAllPluginKinds) names.push_back(kind_name(k));
  std::string msg = "unknown plugin kind '" + kind_text + "'";
  if (auto hint = did_you_mean(kind_text, names); !hint.empty()) msg += "; " + hint;
  throw Error(ErrorCategory::kUsage, msg + "\n  kinds: " + join(names));
}

int list_plugins(const Registry& registry, const std::string& kind_text) {
  std::vector<PluginKind> kinds;
  if (kind_text.empty()) kinds.assign(std::begin(kAllPluginKinds), std::end(kAllPluginKinds));
  else kinds.push_back(kind_or_throw(kind_text));
  for (PluginKind k : kinds) {
    std::printf("%s\n", kind_name(k).c_str());
    const auto plugins = registry.list(k);
    if (plugins.empty()) std::printf("  (none yet)\n");
    for (const PluginInfo* info : plugins)
      std::printf("  %s %s\n", pad(info->name, 24).c_str(), info->summary.c_str());
  }
  return 0;
}

const PluginInfo& plugin_or_throw(const Registry& registry, const std::string& what) {
  const auto slash = what.find('/');
  if (slash == std::string::npos)
    throw Error(ErrorCategory::kUsage, "expected KIND/NAME, got '" + what + "'\n  example: vibroheap describe excitation/sinusoidal");
  const PluginKind kind = kind_or_throw(what.substr(0, slash));
  const std::string name = what.substr(slash + 1);
  const PluginInfo* info = registry.find(kind, name);
  if (!info) {
    std::string msg = "unknown " + kind_name(kind) + " '" + name + "'";
    if (auto hint = did_you_mean(name, registry.names(kind)); !hint.empty()) msg += "; " + hint;
    throw Error(ErrorCategory::kUsage, msg + "\n  available: " + join(registry.names(kind)));
  }
  return *info;
}

int describe_plugin(const Registry& registry, const std::string& what) {
  const PluginInfo* info = &plugin_or_throw(registry, what);
  std::printf("%s/%s — %s\n\n%s\n\nsource: %s\n\nparameters:\n", kind_name(info->kind).c_str(), info->name.c_str(),
              info->summary.c_str(), info->doc.c_str(), info->source_file.c_str());
  std::printf("  %s %s %s %s %s %s\n", pad("name", 24).c_str(), pad("type", 9).c_str(), pad("unit", 13).c_str(),
              pad("default", 14).c_str(), pad("constraint", 28).c_str(), "description");
  for (const ParameterSpec& p : info->parameters.specs()) {
    std::printf("  %s %s %s %s %s %s\n", pad(p.name, 24).c_str(), pad(type_shown(p), 9).c_str(), pad(p.unit, 13).c_str(),
                pad(p.default_str(), 14).c_str(), pad(p.constraint_str().empty() ? "-" : p.constraint_str(), 28).c_str(),
                p.doc.c_str());
  }
  return 0;
}

int describe_json(const Registry& registry, const std::string& what) {
  if (!what.empty()) {
    std::printf("%s\n", plugin_json(plugin_or_throw(registry, what)).dump(2).c_str());
    return 0;
  }
  std::printf("%s\n", plugins_json(registry).dump(2).c_str());
  return 0;
}

int print_summary(const std::string& what) {
  std::filesystem::path file = what;
  if (std::filesystem::is_directory(file)) file = std::filesystem::exists(file / "run.h5") ? file / "run.h5" : file / "ensemble.h5";
  if (!std::filesystem::exists(file))
    throw Error(ErrorCategory::kIo, "no run file at '" + what + "' (expected DIR/run.h5, DIR/ensemble.h5 or an .h5 file)");
  const auto entries = read_summary(file);
  if (entries.empty()) {
    std::printf("%s holds no /summary (written by runs of this version and later)\n", file.c_str());
    return 0;
  }
  auto shown = [](double x) {
    if (std::isnan(x)) return std::string("-");
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", x);
    return std::string(text);
  };
  std::size_t width = 4;
  for (const SummaryEntry& e : entries) width = std::max(width, e.name.size());
  std::printf("%s\n  %s %s %s %s %s %s\n", file.c_str(), pad("name", width).c_str(), pad("value", 13).c_str(), pad("1σ", 11).c_str(),
              pad("unit", 8).c_str(), pad("thesis", 10).c_str(), "what");
  for (const SummaryEntry& e : entries)
    std::printf("  %s %s %s %s %s %s\n", pad(e.name, width).c_str(), pad(shown(e.value), 13).c_str(), pad(shown(e.sigma), 11).c_str(),
                pad(e.unit, 8).c_str(), pad(shown(e.thesis), 10).c_str(), e.description.c_str());
  return 0;
}

// `recorded`: a sweep.json whose study_text is used instead of the file at `path`, so that every
// point of a sweep runs the study as the sweep read it, whatever happens to the file meanwhile;
// `path` still names it (messages, files relative to the study).
StudyFile load_with_overrides(const std::string& path, const std::vector<std::string>& overrides, const std::string& recorded = "") {
  StudyFile file;
  if (recorded.empty()) {
    file = load_study_file(path);
  } else {
    Json sweep;
    try {
      sweep = Json::parse(read_text_file(recorded, "sweep record").value_or(""));
    } catch (const Json::exception& e) {
      throw Error(ErrorCategory::kIo, "cannot read the sweep record " + recorded + ": " + e.what());
    }
    if (!sweep.contains("study_text") || !sweep["study_text"].is_string())
      throw Error(ErrorCategory::kIo, "the sweep record " + recorded + " holds no study_text");
    file = parse_study_text(sweep["study_text"].get<std::string>(), path);
  }
  Diagnostics all;
  for (const auto& o : overrides) {
    try {
      apply_override(file, o);
    } catch (const ConfigError& e) {
      for (const auto& d : e.diagnostics().items()) all.add(d);
    }
  }
  if (!all.empty()) throw ConfigError(std::move(all));
  return file;
}

// A plugin table given on the command line (`analyze`, `fit`), checked like a study file's.
ParameterSet resolve_command_table(const std::string& table, const std::string& origin, PluginKind kind,
                                   const std::vector<std::string>& overrides, const Registry& registry) {
  StudyFile file = parse_study_text(table, origin);
  Diagnostics problems;
  for (const auto& o : overrides) {
    try {
      apply_override(file, o);
    } catch (const ConfigError& e) {
      for (const auto& d : e.diagnostics().items()) problems.add(d);
    }
  }
  const ParameterSet config = resolve_plugin(file.root, kind, "", registry, problems);
  if (!problems.empty()) throw ConfigError(std::move(problems));
  return config;
}

std::filesystem::path default_out_dir(const std::string& study_path, const std::string& type) {
  std::filesystem::path p(study_path);
  std::string name = p.stem().string();
  if (name == "study" && p.has_parent_path() && p.parent_path().has_filename()) name = p.parent_path().filename().string();
  if (name.empty()) name = type;
  return std::filesystem::path("runs") / name;
}

// A mistyped verb reaches CLI11 as an extra positional ("A subcommand is required"); name the
// verb the user most likely meant instead.
std::optional<std::string> unknown_verb_message(const CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return std::nullopt;
  std::vector<std::string> verbs;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) verbs.push_back(sub->get_name());
  const std::string given = argv[1];
  if (std::find(verbs.begin(), verbs.end(), given) != verbs.end()) return std::nullopt;
  std::string msg = "error: unknown command '" + given + "'";
  if (auto hint = did_you_mean(given, verbs); !hint.empty()) msg += "; " + hint;
  return msg + "\n  commands: " + join(verbs) + "\n  help: vibroheap --help, vibroheap COMMAND --help\n";
}

}  // namespace

namespace vibroheap {

int run_cli(int argc, char** argv) {
  // Before anything else, so every verb (analyze and fit too) unwinds on SIGINT/SIGTERM and removes
  // its partial output instead of being killed where it stands.
  install_interrupt_handlers();
  CLI::App app{"vibroheap — vibration-driven granular flow: DEM, continuum transport laws, fitting"};
  app.set_version_flag("--version", std::string("vibroheap ") + kVersion + " (" + kGitSha + ")");
  app.require_subcommand(1);
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "no progress output on stderr");

  std::string list_kind;
  auto* list = app.add_subcommand("list", "list plugins by kind");
  list->add_option("KIND", list_kind, "contact_law, excitation, transport_law, fitting_model or study");

  std::string describe_what;
  auto* describe = app.add_subcommand("describe", "print a plugin's doc and parameter table");
  describe->add_option("KIND/NAME", describe_what, "e.g. excitation/seismic_decay (with --json: optional, all plugins)");
  bool as_json = false;
  describe->add_flag("--json", as_json, "machine-readable: every parameter with type, unit, SI factor, default, constraint, doc");

  std::string study_path;
  std::vector<std::string> overrides;
  auto* validate = app.add_subcommand("validate", "check a study file completely without running it");
  validate->add_option("STUDY", study_path, "study TOML file")->required();
  validate->add_option("--set", overrides, "override a key: key.path=value (repeatable)");
  std::vector<std::string> sweeps;
  validate->add_option("--sweep", sweeps, "sweep a key: KEY=V1,V2,... (repeatable; every point is validated)");

  std::string out_dir;
  EngineOptions engine;  // run --engine/--np/--launcher, import lammps
  std::vector<double> analyze_positions;
  bool no_plot = false;
  int threads = 0;
  auto* run = app.add_subcommand("run", "run a study: writes DIR/run.h5 and DIR/figures/*.png");
  run->add_option("STUDY", study_path, "study TOML file")->required();
  run->add_option("--set", overrides, "override a key: key.path=value (repeatable; recorded in the output)");
  run->add_option("--out", out_dir, "output directory (default runs/<study name>)");
  const CLI::Range thread_range(0, 4096);  // CLI11's NonNegativeNumber prints its bound as 1.8e308 in full
  run->add_option("--threads", threads, "most OpenMP threads for studies that use them (default: all cores; fewer run while they are faster)")->check(thread_range);
  bool overwrite = false;
  run->add_flag("--no-plot", no_plot, "write the HDF5 file only");
  run->add_flag("--overwrite", overwrite, "discard an unfinished (resumable) run in the output directory");
  run->add_flag("-q,--quiet", quiet, "no progress output on stderr");
  run->add_option("--sweep", sweeps, "sweep a key: KEY=V1,V2,... (repeatable; adds to or replaces the file's [sweep])");
  int jobs = 0;
  run->add_option("--jobs", jobs, "sweep points run at once, each its own process (default: one per core)")->check(CLI::Range(1, 4096));
  std::string shard_text;
  run->add_option("--shard", shard_text, "run only the sweep points I, I+N, ... of a sweep: I/N, e.g. $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT");
  bool as_point = false;
  run->add_flag("--point", as_point, "run the file as one plain study, ignoring its [sweep] (how a sweep runs its points)");
  std::string recorded_study;
  run->add_option("--recorded-study", recorded_study, "with --point: the study's text from this sweep.json, as the sweep read it "
                                                      "(how a sweep runs its points)");
  run->add_option("--engine", engine.name, "vibroheap (default) or lammps: hand the grains to LAMMPS (dem_heap; docs/lammps.md)")
      ->check(CLI::IsMember({"vibroheap", "lammps"}));
  run->add_option("--np", engine.ranks, "--engine lammps: MPI ranks (default 1)")->check(CLI::Range(1, 10000000));
  run->add_option("--launcher", engine.launcher, "--engine lammps: how to start MPI, e.g. \"srun\" or \"mpirun --bind-to core\" (default mpirun for --np > 1)");

  std::string summary_what;
  auto* summary_verb = app.add_subcommand("summary", "print a run's headline numbers (/summary) as a table");
  summary_verb->add_option("DIR", summary_what, "a run directory (run.h5), a sweep directory (ensemble.h5) or an .h5 file")->required();

  std::string collect_dir;
  auto* collect = app.add_subcommand("collect", "build a sweep's results table, ensemble fits and figures from its finished points");
  collect->add_option("DIR", collect_dir, "the sweep directory (holding sweep.json and points/)")->required();
  collect->add_flag("--no-plot", no_plot, "write the HDF5 and CSV files only");
  collect->add_flag("-q,--quiet", quiet, "no progress output on stderr");

  std::string export_format, export_file, export_group, export_out;
  auto* export_verb = app.add_subcommand("export", "write one group of a run file as CSV (docs/python.md), or a study as a LAMMPS deck (docs/lammps.md)");
  export_verb->add_option("FORMAT", export_format, "csv (FILE GROUP) or lammps (STUDY)")->required()->check(CLI::IsMember({"csv", "lammps"}));
  export_verb->add_option("FILE", export_file, "csv: a run file (run.h5, ensemble.h5); lammps: a dem_heap study file")->required();
  export_verb->add_option("GROUP", export_group, "csv: e.g. /profiles/h, /analysis/h, /fits/h/ndt, /observables/base_force");
  export_verb->add_option("--out", export_out, "csv: the CSV file (default: the group's name with / as _, .csv); lammps: the directory (default runs/<study>_lammps)");
  export_verb->add_option("--set", overrides, "lammps: override a key of the study (repeatable)");

  std::vector<std::string> import_dumps;
  std::string import_format, import_geometry, import_out;
  double import_diameter = 0.5, import_radius = 0;
  std::vector<double> import_positions;
  auto* import_verb = app.add_subcommand("import", "measure a LAMMPS granular dump sequence into a run file (docs/lammps.md)");
  import_verb->add_option("FORMAT", import_format, "lammps")->required()->check(CLI::IsMember({"lammps"}));
  import_verb->add_option("DUMP", import_dumps, "dump custom text files, gzipped or not, in time order (id type x y [z] radius [vx vy [vz]])")->required();
  import_verb->add_option("--out", import_out, "output directory (default runs/<first dump's stem>)");
  import_verb->add_option("--geometry", import_geometry, "planar (2D dumps) or axisymmetric (3D dumps); default from the dumps")
      ->check(CLI::IsMember({"planar", "axisymmetric"}));
  import_verb->add_option("--base-type", engine.import_base_type, "atom type of the base grains (default 2)");
  import_verb->add_option("--grain-diameter", import_diameter, "d in mm: the dumps' unit of length (default 0.5)")->check(CLI::PositiveNumber);
  import_verb->add_option("--radius", import_radius, "R in mm (default: from the base grains, their largest |x| (2D) or r (3D) + d/2)")
      ->check(CLI::PositiveNumber);
  import_verb->add_option("--dt", engine.import_dt, "the dumps' time step in sqrt(d/g), where they carry no ITEM: TIME")->check(CLI::PositiveNumber);
  import_verb->add_option("--positions", import_positions, "analysis positions in mm (default R/4, R/2, 3R/4)")->delimiter(',');
  import_verb->add_flag("--no-plot", no_plot, "write the HDF5 file only");
  import_verb->add_flag("-q,--quiet", quiet, "no progress output on stderr");

  std::string resume_dir;
  auto* resume = app.add_subcommand("resume", "continue an interrupted checkpointed run (dem_heap) to its end and finish it");
  resume->add_option("DIR", resume_dir, "the run directory holding checkpoint.h5")->required();
  resume->add_option("--threads", threads, "most OpenMP threads (default: all cores; fewer run while they are faster; results do not depend on it)")->check(thread_range);
  resume->add_flag("--no-plot", no_plot, "write the HDF5 file only");
  double until = 0;
  auto* until_option = resume->add_option("--until", until, "lengthen a finished (or unfinished) run: vibrate on to vibration_time = T seconds");
  resume->add_option("--np", engine.ranks, "a LAMMPS run: MPI ranks (default 1; never taken from the run directory)")->check(CLI::Range(1, 10000000));
  resume->add_option("--launcher", engine.launcher, "a LAMMPS run: how to start MPI, as for run (never taken from the run directory)");
  resume->add_flag("--point", as_point, "the sweep that runs this point holds its directory's lock (how a sweep resumes its points)");
  resume->add_flag("-q,--quiet", quiet, "no progress output on stderr");

  std::string analyze_file_path, analyze_group = "/profiles/h";
  auto* analyze = app.add_subcommand("analyze", "run the profile analysis on a run file or a profile CSV");
  analyze->add_option("FILE", analyze_file_path, "a vibroheap run file (.h5) or a lab profile CSV (docs/profile-csv.md)")->required();
  analyze->add_option("--group", analyze_group, "the profile group in a run file (default /profiles/h)");
  analyze->add_option("--positions", analyze_positions, "analysis positions in mm, e.g. 10,20,30")->delimiter(',');
  analyze->add_option("--set", overrides, "override a key of the analysis, e.g. slope_window=8");
  analyze->add_option("--out", out_dir, "output directory (default runs/<file stem>_analysis)");
  analyze->add_flag("--no-plot", no_plot, "write the HDF5 file only");
  analyze->add_flag("-q,--quiet", quiet, "no progress output on stderr");

  std::string fit_model, fit_file_path, fit_label = "h";
  auto* fit = app.add_subcommand("fit", "fit a model to a run file's /analysis or to a CSV of named columns");
  fit->add_option("MODEL", fit_model, "a fitting_model, e.g. ndt, roering1999 (`vibroheap list fitting_model`)")->required();
  fit->add_option("FILE", fit_file_path, "a run file with /analysis/<label>, or a CSV with a header of column names")->required();
  fit->add_option("--label", fit_label, "the analysis in a run file (default h; a continuum run: h_ndt, ...)");
  fit->add_option("--set", overrides, "a parameter of the model, e.g. fix_friction=false");
  fit->add_option("--out", out_dir, "output directory (default runs/<file stem>_fit_<model>)");
  fit->add_flag("--no-plot", no_plot, "write the HDF5 file only");
  fit->add_flag("-q,--quiet", quiet, "no progress output on stderr");

  std::string plot_dir;
  auto* plot = app.add_subcommand("plot", "(re)draw the figures of a finished run");
  plot->add_option("DIR", plot_dir, "a run directory holding run.h5")->required();
  plot->add_flag("-q,--quiet", quiet, "no progress output on stderr");

  if (auto message = unknown_verb_message(app, argc, argv)) {
    std::fputs(message->c_str(), stderr);
    return static_cast<int>(ErrorCategory::kUsage);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : static_cast<int>(ErrorCategory::kUsage);
  }

  // What every running verb shares: the parsed flags as RunOptions, and the files it reports.
  auto run_options = [&](std::filesystem::path dir) {
    RunOptions options;
    options.quiet = quiet;
    options.plot = !no_plot;
    options.overwrite = overwrite;
    options.threads = threads;  // to the engine itself: OpenMP read OMP_NUM_THREADS long before
    options.engine = engine;
    options.out_dir = std::move(dir);
    options.directory_locked = as_point;
    return options;
  };
  auto report = [](const RunResult& result) {
    std::printf("wrote %s\n", result.data_file.c_str());
    for (const auto& f : result.figures) std::printf("wrote %s\n", f.c_str());
    return 0;
  };
  try {
    const Registry registry = make_registry();
    if (*list) return list_plugins(registry, list_kind);
    if (*describe) {
      if (as_json) return describe_json(registry, describe_what);
      if (describe_what.empty()) throw Error(ErrorCategory::kUsage, "describe: give KIND/NAME, or --json for every plugin\n  example: vibroheap describe excitation/sinusoidal");
      return describe_plugin(registry, describe_what);
    }
    if (*validate) {
      StudyFile file = load_with_overrides(study_path, overrides);
      const EnsembleSpec ensemble = take_ensemble(file, sweeps);
      if (ensemble.sweeps()) {
        const std::size_t count = sweep_point_count(ensemble);
        const std::string type = validate_points(file, ensemble, registry);
        std::printf("%s: valid sweep of %zu %s points\n", study_path.c_str(), count, type.c_str());
        return 0;
      }
      const ParameterSet config = validate_study(file, registry);
      std::printf("%s: valid %s study\n", study_path.c_str(), config.type().c_str());
      return 0;
    }
    if (*export_verb && export_format == "lammps") {
      if (!export_group.empty()) throw Error(ErrorCategory::kUsage, "export lammps STUDY takes no GROUP (that is export csv FILE GROUP)");
      StudyFile file = load_with_overrides(export_file, overrides);
      take_ensemble(file, {});
      std::filesystem::path dir = export_out.empty() ? std::filesystem::path(default_out_dir(export_file, "dem_heap").string() + "_lammps")
                                                     : std::filesystem::path(export_out);
      export_study(file, registry, run_options(dir));
      return 0;
    }
    if (*import_verb) {
      // The dumps are measured as a dem_heap run of the same geometry would be (studies/dem_heap).
      std::vector<std::filesystem::path> dumps(import_dumps.begin(), import_dumps.end());
      dem::DumpFrame first;
      dem::read_lammps_dump_frames({dumps.front()}, [&](const dem::DumpFrame& f) { first = f; });
      const int dimension = import_geometry.empty() ? first.dimension : import_geometry == "planar" ? 2 : 3;
      if (dimension != first.dimension)
        throw Error(ErrorCategory::kUsage, "import lammps --geometry " + import_geometry + ": the dumps are " + std::to_string(first.dimension) +
                                               "D; planar profiles come from 2D dumps, axisymmetric ones from 3D dumps");
      double radius = import_radius / import_diameter;
      if (!(radius > 0)) {
        for (std::size_t k = 0; k < first.id.size(); ++k)
          if (first.type[k] == engine.import_base_type)
            radius = std::max(radius, (dimension == 2 ? std::fabs(first.position[k][0]) : std::hypot(first.position[k][0], first.position[k][1])) + 0.5);
        if (!(radius > 0))
          throw Error(ErrorCategory::kUsage, "import lammps: the last frame of " + dumps.front().string() + " has no grains of the base type " +
                                                 std::to_string(engine.import_base_type) + "; give --base-type T or --radius MM");
      }
      const double R = radius * import_diameter;
      std::string positions;
      if (import_positions.empty()) import_positions = {0.25 * R, 0.5 * R, 0.75 * R};
      for (double p : import_positions) positions += (positions.empty() ? "" : ", ") + exact_number_str(p);
      const std::string text = "type = \"dem_heap\"\ndimension = \"" + std::to_string(dimension) + "\"\nradius = " + exact_number_str(R) +
                               "\ngrain_diameter = " + exact_number_str(import_diameter) + "\npositions = [" + positions + "]\n";
      StudyFile file = parse_study_text(text, "vibroheap import lammps");
      RunOptions options = run_options(import_out.empty() ? std::filesystem::path("runs") / dumps.front().stem() : std::filesystem::path(import_out));
      options.engine.import_dumps = dumps;
      return report(run_study(file, registry, options));
    }
    if (*export_verb) {
      if (export_group.empty()) throw Error(ErrorCategory::kUsage, "export csv FILE GROUP: give the group, e.g. /profiles/h");
      std::string name = export_group;
      std::replace(name.begin(), name.end(), '/', '_');
      if (name.find_first_not_of('_') == std::string::npos)
        throw Error(ErrorCategory::kUsage, "export csv FILE " + export_group + ": give one group of the file, not its root, e.g. "
                                           "/profiles/h, /analysis/h, /fits/h/ndt, /observables/base_force");
      const std::filesystem::path out = export_out.empty() ? std::filesystem::path(name.substr(name.find_first_not_of('_')) + ".csv")
                                                           : std::filesystem::path(export_out);
      const std::size_t rows = export_csv(export_file, export_group, out);
      std::printf("wrote %s (%zu rows)\n", out.c_str(), rows);
      return 0;
    }
    if (*summary_verb) return print_summary(summary_what);
    if (*collect) {
      for (const auto& f : collect_ensemble(collect_dir, registry, quiet, !no_plot)) std::printf("wrote %s\n", f.c_str());
      return 0;
    }
    if (*run) {
      StudyFile file = load_with_overrides(study_path, overrides, as_point ? recorded_study : "");
      const EnsembleSpec ensemble = take_ensemble(file, as_point ? std::vector<std::string>{} : sweeps);
      if (ensemble.sweeps() && !as_point) {
        SweepOptions options;
        options.study_path = study_path;
        options.overrides = overrides;
        options.sweeps = sweeps;
        options.jobs = jobs;
        options.threads = threads;
        options.quiet = quiet;
        options.plot = !no_plot;
        options.overwrite = overwrite;
        options.engine = engine;
        if (!shard_text.empty()) {
          const auto slash = shard_text.find('/');
          try {
            if (slash == std::string::npos) throw std::invalid_argument("no slash");
            // Digits only: stoul would read "-1" as the largest number.
            if (shard_text.find_first_not_of("0123456789/") != std::string::npos) throw std::invalid_argument("not digits");
            std::size_t used = 0;
            options.shard = std::stoul(shard_text.substr(0, slash), &used);
            if (used != slash) throw std::invalid_argument("trailing");
            options.shards = std::stoul(shard_text.substr(slash + 1), &used);
            if (used != shard_text.size() - slash - 1) throw std::invalid_argument("trailing");
          } catch (const std::exception&) {
            throw Error(ErrorCategory::kUsage, "--shard " + shard_text + ": expected I/N with whole numbers 0 <= I < N, e.g. --shard 0/4 "
                                               "(the first of four shards)");
          }
        }
        options.out_dir = out_dir.empty() ? default_out_dir(study_path, "sweep") : std::filesystem::path(out_dir);
        return run_sweep(file, ensemble, options, registry);
      }
      if (!shard_text.empty() || jobs != 0)
        throw Error(ErrorCategory::kUsage, "--jobs and --shard are for sweeps: this study has no [sweep] and no --sweep was given");
      return report(run_study(file, registry,
                              run_options(out_dir.empty() ? default_out_dir(study_path, resolve_study(file, registry).type())
                                                          : std::filesystem::path(out_dir))));
    }
    if (*resume) {
      if (until_option->count() > 0 && !(std::isfinite(until) && until > 0))
        throw Error(ErrorCategory::kUsage, "--until " + exact_number_str(until) + ": expected a finite time > 0 in seconds");
      const std::filesystem::path dir = resume_dir;
      const StudyFile file = checkpointed_study(dir, until_option->count() > 0 ? std::optional<double>(until) : std::nullopt, registry);
      RunOptions options = run_options(dir);
      options.resume = true;
      return report(run_study(file, registry, options));
    }
    if (*fit) {
      const ParameterSet config = resolve_command_table("type = " + json_quote(fit_model) + "\n", "vibroheap fit",
                                                        PluginKind::kFittingModel, overrides, registry);
      const std::filesystem::path dir = out_dir.empty() ? std::filesystem::path("runs") /
                                                              (std::filesystem::path(fit_file_path).stem().string() + "_fit_" + fit_model)
                                                        : std::filesystem::path(out_dir);
      return report(fit_file(fit_file_path, fit_label, {config}, registry, run_options(dir)));
    }
    if (*analyze) {
      // The analysis is configured like a study table, so the same schema checks and messages apply.
      std::string table = "type = \"profile_analysis\"\n";
      if (!analyze_positions.empty()) {
        table += "positions = [";
        for (std::size_t i = 0; i < analyze_positions.size(); ++i)
          table += (i ? ", " : "") + std::to_string(analyze_positions[i]);
        table += "]\n";
      }
      const ParameterSet config =
          resolve_command_table(table, "vibroheap analyze", PluginKind::kAnalysis, overrides, registry);
      const std::filesystem::path dir = out_dir.empty() ? std::filesystem::path("runs") /
                                                              (std::filesystem::path(analyze_file_path).stem().string() + "_analysis")
                                                        : std::filesystem::path(out_dir);
      return report(analyze_file(analyze_file_path, analyze_group, config, registry, run_options(dir)));
    }
    if (*plot) {
      for (const auto& f : plot_run(plot_dir, quiet)) std::printf("wrote %s\n", f.c_str());
      return 0;
    }
  } catch (const ConfigError& e) {
    std::fputs(e.what(), stderr);
    return static_cast<int>(e.category());
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return static_cast<int>(e.category());
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "error: out of memory: the run needs more memory than this machine has\n"
                         "  reduce its size (radius, grains, cells, frames) or run it on a larger machine\n");
    return static_cast<int>(ErrorCategory::kRuntime);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: internal: %s\n  please report this with the command that caused it\n", e.what());
    return static_cast<int>(ErrorCategory::kRuntime);
  }
  return 0;
}

}  // namespace vibroheap
