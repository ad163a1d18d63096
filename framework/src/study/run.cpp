#include <algorithm>
#include <cmath>
#include <Eigen/Core>
#include <cstdio>
#include <cstdlib>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <map>
#include <optional>
#include <sstream>

#include "vibroheap/analysis/analysis.hpp"
#include "vibroheap/fitting/fitting_model.hpp"
#include "vibroheap/config/study_file.hpp"
#include "vibroheap/core/json.hpp"
#include "vibroheap/core/registry.hpp"
#include "vibroheap/core/version.hpp"
#include "vibroheap/ensemble/sweep.hpp"
#include "vibroheap/study/study.hpp"
#include "vibroheap/io/paths.hpp"
#include "vibroheap/study/shear_band.hpp"

namespace vibroheap {

Schema study_schema() {
  Schema s;
  s.integer("seed", "1", "master seed of the run; every random plugin derives its stream from it and its key path")
      .defaults(std::int64_t{1}).at_least(0);
  s.plugin("analysis", PluginKind::kAnalysis, "profile analysis run on every profile sequence the study writes")
      .unset_by_default();
  s.plugins("fits", PluginKind::kFittingModel, "fitting models run on every analysis, each as [[fits]]").unset_by_default();
  return s;
}

void RunContext::summarize(std::string name, double value, double sigma, std::string unit, double thesis,
                           std::string description) {
  summary.push_back({std::move(name), value, sigma, std::move(unit), thesis, std::move(description)});
}

void summarize_fit(std::vector<SummaryEntry>& summary, const std::string& key, const FitResult& fit) {
  for (std::size_t i = 0; i < fit.names.size(); ++i)
    summary.push_back({key + "/" + fit.names[i], fit.value[i], fit.fixed[i] ? std::nan("") : fit.stddev[i], fit.units[i],
                       std::nan(""), fit.model + " fit of " + fit.y_name + (fit.fixed[i] ? " (fixed)" : "")});
}

void write_summary(OutputFile& out, const std::vector<SummaryEntry>& entries) {
  if (entries.empty()) return;
  std::vector<std::string> names, units, descriptions;
  std::vector<double> value, sigma, thesis;
  for (const SummaryEntry& e : entries) {
    names.push_back(e.name);
    units.push_back(e.unit);
    descriptions.push_back(e.description);
    value.push_back(e.value);
    sigma.push_back(e.sigma);
    thesis.push_back(e.thesis);
  }
  out.write_strings("/summary/name", names);
  out.write_strings("/summary/unit", units);
  out.write_strings("/summary/description", descriptions);
  out.write("/summary/value", std::span<const double>(value), "see /summary/unit");
  out.write("/summary/sigma", std::span<const double>(sigma), "see /summary/unit");
  out.write("/summary/thesis", std::span<const double>(thesis), "see /summary/unit");
}

std::vector<SummaryEntry> read_summary(const std::filesystem::path& file) {
  const InputFile in(file);
  std::vector<SummaryEntry> entries;
  if (!in.exists("/summary/name")) return entries;
  const auto names = in.read_strings("/summary/name"), units = in.read_strings("/summary/unit"),
             descriptions = in.read_strings("/summary/description");
  const auto value = in.read_reals("/summary/value"), sigma = in.read_reals("/summary/sigma"), thesis = in.read_reals("/summary/thesis");
  for (std::size_t i = 0; i < names.size() && i < value.size() && i < sigma.size() && i < thesis.size(); ++i)
    entries.push_back({names[i], value[i], sigma[i], i < units.size() ? units[i] : "", thesis[i],
                       i < descriptions.size() ? descriptions[i] : ""});
  return entries;
}

void RunContext::publish_profiles(const std::string& label, ProfileSequence seq) {
  // A solver or the DEM handing over a non-finite profile is a failed run, not data.
  check_profiles(seq, config.type() + " /profiles/" + label, ErrorCategory::kRuntime);
  write_profiles(out, "/profiles/" + label, seq);
  profiles.emplace_back(label, std::move(seq));
}

void RunContext::publish_depth_profiles(const std::string& label, DepthProfiles depth) {
  depth_profiles.emplace_back(label, std::move(depth));
}

namespace {

// Runs a program with its arguments (no shell) and waits for it; returns its wait status.
int run_program(const std::vector<std::string>& argv) {
  const pid_t child = fork();
  if (child < 0) throw Error(ErrorCategory::kIo, std::string("cannot start ") + argv[0] + ": " + std::strerror(errno));
  if (child == 0) {
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    std::fprintf(stderr, "cannot run %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  int status = 0;
  while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

// Every name in a [[fits]] entry's `analyses` must be an analysis of this run (its profiles are
// known once the study has run, before any analysis): a misspelt one would silently fit nothing.
void check_fit_aims(const std::vector<ParameterSet>& fits, const RunContext& ctx) {
  std::vector<std::string> known;
  for (const auto& [label, seq] : ctx.profiles) {
    known.push_back(label);
    if (ctx.profile_laws.count(label)) known.push_back(ctx.profile_laws.at(label).type());
  }
  Diagnostics problems;
  for (const ParameterSet& f : fits) {
    if (!f.has("analyses")) continue;
    for (const std::string& name : split_names(f.text("analyses"))) {
      if (std::find(known.begin(), known.end(), name) != known.end()) continue;
      std::string message = "'" + name + "' is no analysis of this run";
      if (auto hint = did_you_mean(name, known); !hint.empty()) message += "; " + hint;
      problems.add(value_problem(f, "analyses", message + " (its analyses: " + join(known) + ")"));
    }
  }
  if (!problems.empty()) throw ConfigError(problems);
}

// The run file's companions, once it is committed (RunContext::companion_files).
void write_companions(const RunContext& ctx, const std::filesystem::path& dir) {
  for (const auto& [name, text] : ctx.companion_files) write_file_atomically(output_path(dir, name, "a companion file"), text);
}

std::unique_ptr<Study> build(const ParameterSet& config, const Registry& registry) {
  return registry.create<Study>(config, static_cast<std::uint64_t>(config.integer("seed")));
}

std::string library_versions() {
  return Json{{"hdf5", hdf5_version()},
              {"eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                            std::to_string(EIGEN_MINOR_VERSION)},
              {"toml11", VIBROHEAP_TOML11_VERSION},
              {"ceres", VIBROHEAP_CERES_VERSION}}
      .dump();
}

}  // namespace

namespace {

// Display unit for a figure axis: SI data drawn in the units the field uses.
std::pair<double, std::string> display(const std::string& unit) {
  if (unit == "m/s") return {1e3, "mm/s"};
  if (unit == "m^2/s") return {1e6, "mm²/s"};
  if (unit == "m") return {1e3, "mm"};
  return {1.0, unit == "1" ? "" : unit};
}

// Models fitted to the same data (the same y column, the same values) side by side: which the data
// prefer by AIC and BIC, and by how much (Δ, and the Akaike weights exp(−ΔAIC/2)/Σ). Printed and
// kept as /fits/<label> attributes `comparison` and `preferred_by_aic`. Fits of different data
// (v̄ for one model, q for another) are not compared: their criteria do not share a likelihood.
void compare_fits(const std::vector<FitResult>& results, const std::vector<std::string>& names, const std::string& label,
                  OutputFile& out) {
  std::vector<std::size_t> same;
  for (std::size_t i = 0; i < results.size(); ++i)
    if (results[i].y_name == results.front().y_name && results[i].y == results.front().y) same.push_back(i);
  if (same.size() < 2) return;
  std::vector<FitStatistics> q;
  double best_aic = INFINITY, best_bic = INFINITY, weights = 0;
  for (std::size_t i : same) {
    q.push_back(fit_statistics(results[i]));
    best_aic = std::min(best_aic, q.back().aic);
    best_bic = std::min(best_bic, q.back().bic);
  }
  for (const auto& s : q) weights += std::exp(-(s.aic - best_aic) / 2);
  char line[256];
  std::snprintf(line, sizeof line, "model comparison on %s (the same %zu values of %s):\n  %-20s %4s %12s %10s %8s %10s %8s\n",
                label.c_str(), results.front().y.size(), results.front().y_name.c_str(), "model", "N", "χ²_ν", "AIC", "ΔAIC",
                "weight", "ΔBIC");
  std::string text = line;
  std::string preferred;
  for (std::size_t k = 0; k < same.size(); ++k) {
    if (q[k].aic == best_aic) preferred = names[same[k]];
    std::snprintf(line, sizeof line, "  %-20s %4zu %12.4g %10.5g %8.3g %10.3g %8.3g\n", names[same[k]].c_str(), q[k].free,
                  q[k].reduced_chi_square, q[k].aic, q[k].aic - best_aic, std::exp(-(q[k].aic - best_aic) / 2) / weights,
                  q[k].bic - best_bic);
    text += line;
  }
  std::printf("%s", text.c_str());
  out.set_attribute("/fits/" + label, "comparison", text);
  out.set_attribute("/fits/" + label, "preferred_by_aic", preferred);
}

}  // namespace

// Each fitting model on one table: /fits/<label>/<model>, a printed table, and a figure.
std::vector<FitResult> run_fits(const std::vector<ParameterSet>& models, const FitData& data, const std::string& label,
                                const Registry& registry, OutputFile& out, std::vector<Figure>& figures,
                                std::vector<SummaryEntry>* summary) {
  throw_if_interrupted("the fits");
  std::vector<FitResult> results;
  std::vector<std::string> names;
  std::map<std::string, int> seen;
  for (const ParameterSet& m : models) {
    const auto model = registry.create<FittingModel>(m, 1);
    const FitResult r = model->fit(data);
    // A fit of a law names its law (law_ndt, law_roering1999): two laws' fits of one analysis sit side by side.
    const std::string base = m.children().count("law") ? m.type() + "_" + m.plugin("law").type() : m.type();
    const int repeat = seen[base]++;
    const std::string name = base + (repeat ? "_" + std::to_string(repeat) : "");
    const std::string group = "/fits/" + label + "/" + name;
    write_fit(out, group, r);
    if (summary) summarize_fit(*summary, "fits/" + label + "/" + name, r);
    out.set_attribute(group, "model_parameters", m.to_json());
    std::printf("fit of %s:\n%s", label.c_str(), r.table().c_str());
    const auto [xs, xu] = display(r.x_unit);
    const auto [ys, yu] = display(r.y_unit);
    Figure fig{.name = "fit_" + label + "_" + name, .title = "Fit of " + name + " to " + label,
               .panels = {Panel{.xlabel = r.x_name + (xu.empty() ? "" : " [" + xu + "]"),
                                .ylabel = r.y_name + (yu.empty() ? "" : " [" + yu + "]"),
                                .series = {{.x = group + "/x", .y = group + "/y", .label = "data", .x_scale = xs,
                                            .y_scale = ys, .style = "points"},
                                           {.x = group + "/curve_x", .y = group + "/curve_y", .label = name + " fit",
                                            .x_scale = xs, .y_scale = ys, .color = "black"}}},
                          // The residuals, where a misfit that a good χ²_ν hides shows as a pattern in x.
                          Panel{.xlabel = r.x_name + (xu.empty() ? "" : " [" + xu + "]"),
                                .ylabel = "data − fit" + (yu.empty() ? "" : " [" + yu + "]"),
                                .series = {{.x = group + "/x", .y = group + "/residuals", .label = "residuals", .x_scale = xs,
                                            .y_scale = ys, .style = "points"}}}},
               .share_x = true};
    figures.push_back(std::move(fig));
    results.push_back(r);
    names.push_back(name);
  }
  compare_fits(results, names, label, out);
  return results;
}

namespace {

void write_provenance(OutputFile& out, const std::string& config_json, const std::string& study, std::int64_t seed) {
  out.set_attribute("/parameters", "config", config_json);
  out.set_attribute("/parameters", "study", study);
  out.set_attribute("/parameters", "seed", seed);
  out.set_attribute("/parameters", "vibroheap_version", std::string(kVersion));
  out.set_attribute("/parameters", "git_sha", std::string(kGitSha));
  out.set_attribute("/parameters", "libraries", library_versions());
}

// What the study implied for its followers (its excitation's v_vib, ...), in SI, so that
// `vibroheap fit` of this file links its models the same way: /parameters attributes derived.<name>.
void write_derived_values(OutputFile& out, const std::vector<DerivedValue>& values) {
  for (const DerivedValue& v : values) {
    const auto* number = std::get_if<double>(&v.value);
    const auto factor = unit_si_factor(v.unit);
    if (!number || !factor) continue;
    out.set_attribute("/parameters", "derived." + v.name, *number * *factor, si_unit_of(v.unit));
    out.set_attribute("/parameters", "derived." + v.name + ".origin", v.origin);
  }
}

std::vector<DerivedValue> read_derived_values(const std::filesystem::path& file) {
  std::vector<DerivedValue> values;
  const InputFile in(file);
  if (!in.exists("/parameters")) return values;
  for (const auto& [name, v] : in.numeric_attributes("/parameters")) {
    if (name.rfind("derived.", 0) != 0) continue;
    const std::string key = name.substr(8);
    values.push_back({key, Value{v}, in.string_attribute("/parameters", name + ".unit"),
                      in.string_attribute("/parameters", name + ".origin") + " of " + file.string()});
  }
  return values;
}

// The depth profiles a dem_heap run file stores (/observables/velocity_profile and
// packing_fraction_profile, [frame × position × depth]); none for other files.
std::optional<DepthProfiles> read_depth_profiles(const std::filesystem::path& file) {
  if (file.extension() != ".h5") return std::nullopt;
  const InputFile in(file);
  const std::string v = "/observables/velocity_profile", phi = "/observables/packing_fraction_profile";
  if (!in.exists(v + "/value") || !in.exists(v + "/depth") || !in.exists(phi + "/value")) return std::nullopt;
  DepthProfiles d;
  d.positions = in.read_reals(v + "/positions");
  d.depth = in.read_reals(v + "/depth");
  d.times = in.read_reals(v + "/time");
  d.velocity = in.read_reals(v + "/value");
  d.packing_fraction = in.read_reals(phi + "/value");
  if (d.depth.size() < 2 || d.velocity.size() != d.times.size() * d.positions.size() * d.depth.size() ||
      d.packing_fraction.size() != d.velocity.size())
    return std::nullopt;
  d.grain_diameter = d.depth[1] - d.depth[0];  // bins of one grain diameter
  return d;
}

// The shear-band stage after an analysis that asks for it (profile_analysis: shear_band, on by default).
void shear_band_if_asked(const ParameterSet& analysis, const DataTable& table, const DepthProfiles& depth,
                         const std::vector<DerivedValue>& derived, const Registry& registry, OutputFile& out,
                         std::vector<Figure>& figures, std::vector<SummaryEntry>& summary) {
  if (!analysis.has("shear_band") || !analysis.flag("shear_band")) return;
  throw_if_interrupted("the shear-band stage");
  run_shear_band(table, depth, ShearBandOptions{analysis.real("shear_band_friction")}, derived, registry, out, figures, summary);
}

}  // namespace

void prepare_out_dir(const RunOptions& options) {
  if (options.resume) return;
  const auto checkpoint = options.out_dir / "checkpoint.h5", result = options.out_dir / "run.h5";
  std::error_code ec;
  if (std::filesystem::exists(checkpoint, ec) && !options.overwrite) {
    std::string phase = "?";
    try {
      phase = InputFile(checkpoint).string_attribute("/study/texts", "phase");
    } catch (const Error&) {
      // unreadable: treat it as unfinished, the safe side
    }
    if (phase != "done")
      throw Error(ErrorCategory::kUsage, "'" + options.out_dir.string() + "' holds an unfinished run (" + checkpoint.string() +
                                             ")\n  continue it with `vibroheap resume " + options.out_dir.string() +
                                             "`, choose another --out, or pass --overwrite to discard it");
  }
  if (std::filesystem::exists(result, ec) && !options.quiet)
    std::fprintf(stderr, "note: replacing the earlier result in %s once this run is complete\n", options.out_dir.c_str());
}

ParameterSet validate_study(const StudyFile& file, const Registry& registry) {
  ParameterSet config = resolve_study(file, registry);
  build(config, registry);  // factories throw ConfigError for physics problems
  return config;
}

namespace {
// A study that cannot hand its grains to the engine asked for is refused before anything runs.
void check_engine(const Study& study, const ParameterSet& config, const std::string& engine) {
  const auto engines = study.engines();
  if (std::find(engines.begin(), engines.end(), engine) == engines.end())
    throw Error(ErrorCategory::kUsage, "--engine " + engine + ": a " + config.type() + " study runs on " + join(engines) +
                                           " only (the LAMMPS engine is for dem_heap studies: docs/lammps.md)");
}

RunContext context_for(const ParameterSet& config, const Registry& registry, const StudyFile& file, OutputFile& out,
                       Progress& progress, const RunOptions& options) {
  RunContext ctx{config, registry, static_cast<std::uint64_t>(config.integer("seed")), out, progress, {}, {}};
  ctx.out_dir = options.out_dir;
  ctx.study_file = &file;
  ctx.resume = options.resume;
  ctx.threads = options.threads;
  ctx.engine = options.engine;
  return ctx;
}
}  // namespace

void export_study(const StudyFile& file, const Registry& registry, RunOptions options) {
  const ParameterSet config = resolve_study(file, registry);
  auto study = build(config, registry);
  check_engine(*study, config, "lammps");
  const DirectoryLock lock(options.out_dir, options.directory_locked);
  OutputFile unused(options.out_dir / "run.h5");  // an export writes no run file: this one stays uncreated
  Progress progress(options.quiet);
  options.engine.name = "lammps";
  options.engine.export_only = true;
  RunContext ctx = context_for(config, registry, file, unused, progress, options);
  study->run(ctx);
}

StudyFile checkpointed_study(const std::filesystem::path& dir, std::optional<double> until, const Registry& registry) {
  const std::filesystem::path checkpoint = dir / "checkpoint.h5";
  if (!std::filesystem::exists(checkpoint))
    throw Error(ErrorCategory::kIo, "no checkpoint in '" + dir.string() + "' (expected " + checkpoint.string() +
                                        ")\n  only checkpointing studies (dem_heap) can be resumed; rerun others with `vibroheap run`");
  const InputFile in(checkpoint);
  const std::string text = in.string_attribute("/study/texts", "study_text");
  if (text.empty()) throw Error(ErrorCategory::kIo, checkpoint.string() + " holds no study file text, so it cannot be resumed");
  StudyFile file = parse_study_text(text, in.string_attribute("/study/texts", "study_path"));
  take_ensemble(file, {});  // a sweep point: its values are among the overrides
  std::istringstream lines(in.string_attribute("/study/texts", "overrides"));
  for (std::string line; std::getline(lines, line);)
    if (!line.empty()) apply_override(file, line);
  if (until) {
    const ParameterSet config = resolve_study(file, registry);
    if (!config.values().count("vibration_time"))
      throw Error(ErrorCategory::kUsage, "--until: a " + config.type() + " study has no vibration_time to lengthen");
    if (*until <= config.real("vibration_time"))
      throw Error(ErrorCategory::kUsage, "--until " + exact_number_str(*until) + ": the run already covers vibration_time = " +
                                             exact_number_str(config.real("vibration_time")) + " s; give a longer time");
    apply_override(file, "vibration_time=" + exact_number_str(*until));  // recorded: later checkpoints keep it
  }
  return file;
}

RunResult run_study(const StudyFile& file, const Registry& registry, const RunOptions& options) {
  const ParameterSet config = resolve_study(file, registry);
  auto study = build(config, registry);
  if (!options.resume) check_engine(*study, config, options.engine.name);
  install_interrupt_handlers();
  const DirectoryLock lock(options.out_dir, options.directory_locked);
  prepare_out_dir(options);

  RunResult result;
  result.data_file = options.out_dir / "run.h5";
  {
    OutputFile out(result.data_file);
    Progress progress(options.quiet, options.progress);
    RunContext ctx = context_for(config, registry, file, out, progress, options);
    study->run(ctx);
    throw_if_interrupted();
    write_provenance(out, config.to_json(), config.type(), config.integer("seed"));
    out.set_attribute("/parameters", "study_file", file.path);
    out.set_attribute("/parameters", "overrides", Json(file.overrides).dump());
    const std::vector<DerivedValue> derived = derived_values(config, registry);
    write_derived_values(out, derived);
    // A fit that cannot be made (too few points, data beyond a fixed μ, no convergence) must not
    // cost the run: its file is committed with what was measured, and the error still fails the
    // command. An interruption is not a failed fit: it leaves no run file, as anywhere else.
    try {
      if (config.has("analysis")) {
        const ParameterSet& analysis_options = config.plugin("analysis");
        const auto analysis = registry.create<Analysis>(analysis_options, ctx.seed);
        const std::vector<ParameterSet> fits = config.has("fits") ? config.plugins("fits") : std::vector<ParameterSet>{};
        check_fit_aims(fits, ctx);
        for (const auto& [label, seq] : ctx.profiles) {
          const DataTable table = analysis->analyze(seq, label, out, ctx.figures);
          const ParameterSet* law = ctx.profile_laws.count(label) ? &ctx.profile_laws.at(label) : nullptr;
          std::vector<ParameterSet> aimed;
          for (const ParameterSet& f : fits)
            if (FittingModel::aims_at(f, label, law)) aimed.push_back(f);
          if (!aimed.empty()) run_fits(aimed, FitData{&table, &seq, &progress, law}, label, registry, out, ctx.figures, &ctx.summary);
          for (const auto& [depth_label, depth] : ctx.depth_profiles)
            if (depth_label == label)
              shear_band_if_asked(analysis_options, table, depth, derived, registry, out, ctx.figures, ctx.summary);
        }
      }
    } catch (const Error& e) {
      if (e.category() == ErrorCategory::kInterrupted || e.category() == ErrorCategory::kTerminated) throw;
      out.set_attribute("/fits", "failed", std::string(e.what()));
      write_summary(out, ctx.summary);
      out.commit();
      write_companions(ctx, options.out_dir);
      std::fprintf(stderr, "note: the run's measurements are saved in %s (without the failed fit); fit them again with "
                           "`vibroheap fit MODEL %s --set ...`\n", result.data_file.c_str(), result.data_file.c_str());
      throw;
    }
    write_summary(out, ctx.summary);
    if (!ctx.figures.empty()) out.set_attribute("/figures", "spec", figures_to_json(ctx.figures));
    out.commit();
    write_companions(ctx, options.out_dir);
  }
  if (options.plot) result.figures = plot_run(options.out_dir, options.quiet, options.threads);
  return result;
}

RunResult analyze_file(const std::filesystem::path& file, const std::string& group, const ParameterSet& analysis,
                       const Registry& registry, const RunOptions& options) {
  const ProfileSequence seq = read_profiles(file, group);
  const auto analyzer = registry.create<Analysis>(analysis, 1);
  const DirectoryLock lock(options.out_dir, options.directory_locked);
  prepare_out_dir(options);
  RunResult result;
  result.data_file = options.out_dir / "run.h5";
  {
    OutputFile out(result.data_file);
    write_provenance(out, analysis.to_json(), "analyze", 1);
    out.set_attribute("/parameters", "source", file.string() + (file.extension() == ".csv" ? "" : ":" + group));
    write_profiles(out, "/profiles/h", seq);
    std::vector<Figure> figures;
    const DataTable table = analyzer->analyze(seq, "h", out, figures);
    // A DEM run file holds its depth profiles: the shear-band stage runs on them as in the run.
    std::vector<SummaryEntry> summary;
    if (const auto depth = read_depth_profiles(file))
      shear_band_if_asked(analysis, table, *depth, read_derived_values(file), registry, out, figures, summary);
    write_summary(out, summary);
    out.set_attribute("/figures", "spec", figures_to_json(figures));
    out.commit();
  }
  if (options.plot) result.figures = plot_run(options.out_dir, options.quiet, options.threads);
  return result;
}

RunResult fit_file(const std::filesystem::path& file, const std::string& label, const std::vector<ParameterSet>& models,
                   const Registry& registry, const RunOptions& options) {
  // What the models need: profiles (a run file's /profiles/<label> or a profile CSV) and/or a table
  // (a run file's /analysis/<label> or a CSV of named columns).
  bool profiles_needed = false, table_needed = false;
  const bool csv = file.extension() == ".csv";
  // A run file knows what its study implied (v_vib of its excitation): the models follow it; a CSV
  // has no excitation, so the user's values stand.
  std::vector<ParameterSet> linked = models;
  if (!csv) {
    Diagnostics problems;
    const auto values = read_derived_values(file);
    for (ParameterSet& m : linked) link_derived_values(m, values, registry, problems);
    if (!problems.empty()) throw ConfigError(std::move(problems));
  }
  for (const auto& m : linked) (registry.create<FittingModel>(m, 1)->needs_profiles() ? profiles_needed : table_needed) = true;
  std::optional<ProfileSequence> seq;
  std::optional<DataTable> table;
  if (profiles_needed) seq = csv ? read_profiles_csv(file) : read_profiles_hdf5(file, "/profiles/" + label);
  if (table_needed) table = read_table(file, label);
  Progress progress(options.quiet);
  const FitData data{table ? &*table : nullptr, seq ? &*seq : nullptr, &progress};
  const DirectoryLock lock(options.out_dir, options.directory_locked);
  prepare_out_dir(options);
  RunResult result;
  result.data_file = options.out_dir / "run.h5";
  {
    OutputFile out(result.data_file);
    Json config = Json::array();
    for (const ParameterSet& m : linked) config.push_back(parameters_json(m));
    write_provenance(out, config.dump(), "fit", 1);
    out.set_attribute("/parameters", "source", file.string() + (file.extension() == ".csv" ? "" : ":/analysis/" + label));
    std::vector<Figure> figures;
    std::vector<SummaryEntry> summary;
    run_fits(linked, data, csv ? "data" : label, registry, out, figures, &summary);
    write_summary(out, summary);
    out.set_attribute("/figures", "spec", figures_to_json(figures));
    out.commit();
  }
  if (options.plot) result.figures = plot_run(options.out_dir, options.quiet, options.threads);
  return result;
}

std::vector<std::filesystem::path> plot_run(const std::filesystem::path& dir, bool quiet, int jobs, const std::string& file_name) {
  const auto data_file = dir / file_name;
  if (!std::filesystem::exists(data_file))
    throw Error(ErrorCategory::kIo, "no run file '" + data_file.string() + "'; run a study with --out " + dir.string() + " first");
  const char* python = std::getenv("VIBROHEAP_PYTHON");
  const char* script = std::getenv("VIBROHEAP_PLOT_SCRIPT");
  const std::string py = python ? python : VIBROHEAP_PYTHON;
  const std::string sc = script ? script : VIBROHEAP_PLOT_SCRIPT;
  const auto fig_dir = dir / "figures";
  require_no_symlink(fig_dir);
  // Python is started directly, never through a shell: no path reaches a command line to be parsed.
  std::vector<std::string> argv{py, sc, data_file.string(), fig_dir.string()};
  if (quiet) argv.push_back("--quiet");
  if (jobs > 0) argv.insert(argv.end(), {"--jobs", std::to_string(jobs)});
  // A truncated or damaged file is told before Python is started, in vibroheap's own words.
  try {
    InputFile check(data_file);
  } catch (const Error&) {
    throw Error(ErrorCategory::kIo, "'" + data_file.string() + "' is not a readable HDF5 file (truncated or damaged?); "
                                    "nothing to plot\n  run the study again to rewrite it");
  }
  const int status = run_program(argv);
  throw_if_interrupted("plotting (" + data_file.string() + " is complete)");
  const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (rc == 3)
    throw Error(ErrorCategory::kIo, "plotting needs matplotlib, h5py and numpy for " + py + " (see its message above); '" +
                                        data_file.string() + "' is complete\n  install them with `bash scripts/setup.sh`, then run "
                                        "`vibroheap plot " + dir.string() + "`");
  if (rc == 6)
    throw Error(ErrorCategory::kIo, "'" + data_file.string() + "' describes a figure whose name is not a plain file name (its "
                                        "message is above): nothing was drawn; the file may have been altered");
  if (rc != 0)
    throw Error(ErrorCategory::kIo, "plotting '" + data_file.string() + "' failed (" + sc + " exited with " +
                                        std::to_string(rc) + ", its message is above)");
  std::vector<std::filesystem::path> pngs;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(fig_dir, ec))
    if (e.path().extension() == ".png") pngs.push_back(e.path());
  std::sort(pngs.begin(), pngs.end());
  return pngs;
}

}  // namespace vibroheap
