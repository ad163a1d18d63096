// collect: the results table of a sweep (one row per point), its [[ensemble_fits]] and its
// [[ensemble_figures]], written to DIR/ensemble.h5 and DIR/ensemble.csv (docs/ensembles.md).

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "vibroheap/core/progress.hpp"
#include "vibroheap/core/registry.hpp"
#include "vibroheap/ensemble/runner.hpp"
#include "vibroheap/fitting/fitting_model.hpp"
#include "vibroheap/io/output_file.hpp"
#include "vibroheap/io/paths.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {

namespace {

using nlohmann::json;

struct Column {
  std::string unit;
  bool text = false;
  std::vector<double> numbers;
  std::vector<std::string> texts;
};

// Columns in order of first appearance; every column has one entry per row.
class ResultsTable {
 public:
  void set(std::size_t row, const std::string& name, double v, const std::string& unit) {
    Column& c = column(name, false, unit);
    c.numbers.resize(rows_, std::nan(""));
    c.numbers[row] = v;
  }
  void set_text(std::size_t row, const std::string& name, const std::string& v) {
    Column& c = column(name, true, "");
    c.texts.resize(rows_);
    c.texts[row] = v;
  }
  void rows(std::size_t n) { rows_ = n; }
  std::size_t rows() const { return rows_; }
  const std::vector<std::string>& order() const { return order_; }
  const Column& at(const std::string& name) const { return columns_.at(name); }
  bool has(const std::string& name) const { return columns_.count(name) > 0; }
  const Column* numeric(const std::string& name) const {
    auto it = columns_.find(name);
    return it == columns_.end() || it->second.text ? nullptr : &it->second;
  }
  std::vector<std::string> numeric_names() const {
    std::vector<std::string> names;
    for (const auto& n : order_)
      if (!columns_.at(n).text) names.push_back(n);
    return names;
  }
  void pad() {
    for (auto& [name, c] : columns_) {
      if (c.text) c.texts.resize(rows_);
      else c.numbers.resize(rows_, std::nan(""));
    }
  }

 private:
  Column& column(const std::string& name, bool text, const std::string& unit) {
    auto [it, fresh] = columns_.try_emplace(name);
    if (fresh) {
      order_.push_back(name);
      it->second.text = text;
      it->second.unit = unit;
    }
    return it->second;
  }
  std::size_t rows_ = 0;
  std::vector<std::string> order_;
  std::map<std::string, Column> columns_;
};

std::string attribute_unit(const InputFile& in, const std::string& object, const std::string& name) {
  try {
    return in.string_attribute(object, name + ".unit");
  } catch (const Error&) {
    return "";  // written without a unit: the table says so rather than guess
  }
}

// Every scalar result of one finished point.
void read_point_results(const std::filesystem::path& file, std::size_t row, ResultsTable& table) {
  const InputFile in(file);
  if (in.exists("/fits"))
    for (const std::string& label : in.members("/fits"))
      for (const std::string& model : in.members("/fits/" + label)) {
        const std::string g = "/fits/" + label + "/" + model;
        if (!in.exists(g + "/names")) continue;
        const auto names = in.read_strings(g + "/names"), units = in.read_strings(g + "/units");
        const auto value = in.read_reals(g + "/value"), sigma = in.read_reals(g + "/stddev");
        for (std::size_t i = 0; i < names.size() && i < value.size() && i < sigma.size(); ++i) {
          const std::string unit = i < units.size() ? units[i] : "";
          table.set(row, "fits/" + label + "/" + model + "/" + names[i], value[i], unit);
          table.set(row, "fits/" + label + "/" + model + "/" + names[i] + "_sigma", sigma[i], unit);
        }
      }
  auto attributes = [&](const std::string& object, const std::string& prefix) {
    for (const auto& [name, v] : in.numeric_attributes(object)) table.set(row, prefix + name, v, attribute_unit(in, object, name));
  };
  if (in.exists("/heap")) attributes("/heap", "heap/");
  if (in.exists("/analysis"))
    for (const std::string& label : in.members("/analysis"))
      if (in.is_group("/analysis/" + label)) attributes("/analysis/" + label, "analysis/" + label + "/");
  if (in.exists("/parameters"))
    for (const auto& [name, v] : in.numeric_attributes("/parameters"))
      if (name.rfind("derived.", 0) == 0) table.set(row, "derived/" + name.substr(8), v, attribute_unit(in, "/parameters", name));
}

// The keys a reserved ensemble table may hold, checked like a plugin table's.
class TableKeys {
 public:
  TableKeys(const ConfigNode& table, std::string path) : table_(table), path_(std::move(path)) {}
  const ConfigNode* get(const std::string& key) {
    known_.push_back(key);
    return table_.get(key);
  }
  std::string text(const std::string& key, const std::string& fallback) {
    const ConfigNode* n = get(key);
    if (!n) return fallback;
    if (n->kind != ConfigNode::Kind::kString) problem(*n, path_ + "." + key + ": expected a string, got " + n->kind_str());
    return n->string;
  }
  double real(const std::string& key, double fallback) {
    const ConfigNode* n = get(key);
    if (!n) return fallback;
    if (n->kind == ConfigNode::Kind::kInt) return double(n->integer);
    if (n->kind != ConfigNode::Kind::kReal || !std::isfinite(n->real))
      problem(*n, path_ + "." + key + ": expected a finite number, got " + n->value_str());
    return n->real;
  }
  bool flag(const std::string& key) {
    const ConfigNode* n = get(key);
    if (n && n->kind != ConfigNode::Kind::kBool) problem(*n, path_ + "." + key + ": expected true or false");
    return n && n->boolean;
  }
  // Unknown keys are errors; `passed_on` names keys that belong to someone else (the model).
  void finish(const std::vector<std::string>& passed_on = {}) {
    for (const auto& [key, node] : table_.table) {
      if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
      if (std::find(passed_on.begin(), passed_on.end(), key) != passed_on.end()) continue;
      std::string msg = "unknown key '" + path_ + "." + key + "'";
      if (auto hint = did_you_mean(key, known_); !hint.empty()) msg += "; " + hint;
      problems_.add(Diagnostic{node.key_where, msg, {"valid keys: " + join(known_)}});
    }
    if (!problems_.empty()) throw ConfigError(std::move(problems_));
  }
  void problem(const ConfigNode& n, std::string message, std::vector<std::string> notes = {}) {
    problems_.add(Diagnostic{n.where, std::move(message), std::move(notes)});
  }

 private:
  const ConfigNode& table_;
  std::string path_;
  std::vector<std::string> known_;
  Diagnostics problems_;
};

[[noreturn]] void refuse(const Location& where, std::string message, std::vector<std::string> notes = {}) {
  Diagnostics d;
  d.add(Diagnostic{where, std::move(message), std::move(notes)});
  throw ConfigError(std::move(d));
}

const Column& require_column(const ResultsTable& table, const std::string& name, const Location& where, const std::string& who) {
  if (const Column* c = table.numeric(name)) return *c;
  std::vector<std::string> names = table.numeric_names();
  std::string msg = who + ": the results table has no numeric column '" + name + "'";
  if (auto hint = did_you_mean(name, names); !hint.empty()) msg += "; " + hint;
  refuse(where, msg, {"columns: " + join(names), "see DIR/ensemble.csv for every column"});
}

double si(const Column& c, double v) {
  const auto f = unit_si_factor(c.unit);
  return f ? v * *f : v;
}

std::string shown_value(double v, int digits = 6) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*g", digits, v);
  return text;
}

void write_csv(const std::filesystem::path& path, const ResultsTable& table) {
  std::string s = "# vibroheap ensemble results: one row per sweep point (docs/ensembles.md)\n# units: ";
  for (std::size_t i = 0; i < table.order().size(); ++i) {
    const Column& c = table.at(table.order()[i]);
    s += (i ? ", " : "") + table.order()[i] + "=" + (c.text ? "text" : c.unit.empty() ? "?" : c.unit);
  }
  s += "\n";
  for (std::size_t i = 0; i < table.order().size(); ++i) s += (i ? "," : "") + table.order()[i];
  s += "\n";
  for (std::size_t r = 0; r < table.rows(); ++r) {
    for (std::size_t i = 0; i < table.order().size(); ++i) {
      const Column& c = table.at(table.order()[i]);
      std::string cell;
      if (c.text) {
        cell = c.texts[r];
        if (cell.find_first_of(",\"\n") != std::string::npos) {
          std::string quoted = "\"";
          for (char ch : cell) quoted += ch == '"' ? std::string("\"\"") : std::string(1, ch);
          cell = quoted + "\"";
        }
      } else {
        cell = exact_number_str(c.numbers[r]);
      }
      s += (i ? "," : "") + cell;
    }
    s += "\n";
  }
  write_file_atomically(path, s);
}

// The unit of a swept key: its schema's, found by walking the resolved config along the path.
std::string key_unit(const ParameterSet& config, const std::string& key, const Registry& registry) {
  const ParameterSet* node = &config;
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    const std::string part = key.substr(start, dot - start);
    if (dot == std::string::npos) {
      const PluginInfo* info = registry.find(node->kind(), node->type());
      const ParameterSpec* spec = info ? info->parameters.find(part) : nullptr;
      return spec ? spec->unit : "";
    }
    if (auto it = node->children().find(part); it != node->children().end()) {
      node = &it->second;
      start = dot + 1;
      continue;
    }
    if (auto it = node->lists().find(part); it != node->lists().end()) {
      const auto next = key.find('.', dot + 1);
      const std::size_t index = std::strtoul(key.substr(dot + 1, next - dot - 1).c_str(), nullptr, 10);
      if (index >= it->second.size() || next == std::string::npos) return "";
      node = &it->second[index];
      start = next + 1;
      continue;
    }
    return "";
  }
}

struct Loaded {
  StudyFile base;
  EnsembleSpec spec;
  std::vector<SweepPoint> points;
  std::string engine = "vibroheap";
};

// The table's own columns and the first parts of the result columns read from the run files.
bool is_result_name(const std::string& key) {
  for (const char* reserved : {"point", "status", "wall_time", "fits", "heap", "analysis", "derived", "sweep"})
    if (key == reserved) return true;
  return false;
}

Loaded load_manifest(const std::filesystem::path& dir) {
  const auto path = dir / "sweep.json";
  const auto text = read_text_file(path, "sweep record");
  if (!text) throw Error(ErrorCategory::kIo, "no sweep in '" + dir.string() + "' (expected " + path.string() +
                                                 ", written by `vibroheap run SWEEP.toml --out " + dir.string() + "`)");
  json m;
  try {
    m = json::parse(*text);
    Loaded l{parse_study_text(m.at("study_text").get<std::string>(), m.at("study").get<std::string>()), {}, {}};
    for (const auto& o : m.at("overrides")) apply_override(l.base, o.get<std::string>());
    l.spec = take_ensemble(l.base, m.at("sweeps").get<std::vector<std::string>>());
    l.points = sweep_points(l.spec);
    if (m.contains("engine")) l.engine = m.at("engine").get<std::string>();
    if (l.engine != "vibroheap" && l.engine != "lammps") throw Error(ErrorCategory::kIo, path.string() + " names an unknown engine");
    const auto& listed = m.at("points");
    bool same = listed.size() == l.points.size();
    for (std::size_t i = 0; same && i < l.points.size(); ++i) same = listed[i].at("name").get<std::string>() == l.points[i].name;
    if (!same) throw Error(ErrorCategory::kIo, path.string() + " lists other points than its own study text gives (edited by hand?)");
    return l;
  } catch (const json::exception& e) {
    throw Error(ErrorCategory::kIo, path.string() + " is damaged (" + e.what() + "); rerun the sweep with --overwrite");
  }
}

// Group the done rows by x (exact value): mean and 1σ over the group (seeds), or a single row's
// own σ column where the group has one member.
struct Grouped {
  std::vector<double> x, mean, err, count;
};
Grouped group_by_x(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>* sigma) {
  std::map<double, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (std::isfinite(x[i]) && std::isfinite(y[i])) groups[x[i]].push_back(i);
  Grouped g;
  for (const auto& [xv, rows] : groups) {
    double sum = 0;
    for (auto r : rows) sum += y[r];
    const double mean = sum / double(rows.size());
    double var = 0;
    for (auto r : rows) var += (y[r] - mean) * (y[r] - mean);
    double err = rows.size() > 1 ? std::sqrt(var / double(rows.size() - 1)) : (sigma ? (*sigma)[rows[0]] : 0.0);
    if (!std::isfinite(err)) err = 0;
    g.x.push_back(xv);
    g.mean.push_back(mean);
    g.err.push_back(err);
    g.count.push_back(double(rows.size()));
  }
  return g;
}

std::string axis_label(const std::string& name, const std::string& unit, double scale) {
  std::string shown = unit;
  if (scale == 1e3 && unit == "m/s") shown = "mm/s";
  else if (scale == 1e3 && unit == "m") shown = "mm";
  return name + (shown.empty() || shown == "1" ? "" : " [" + shown + "]");
}

}  // namespace

std::vector<std::filesystem::path> collect_ensemble(const std::filesystem::path& dir, const Registry& registry, bool quiet,
                                                    bool plot) {
  // Two collects of one sweep (or a sweep's own at its end) take turns: ensemble.h5 has one writer.
  const DirectoryLock lock(dir, false, /*wait=*/true);
  const Loaded sweep = load_manifest(dir);
  const auto& points = sweep.points;
  ResultsTable table;
  table.rows(points.size());
  const ParameterSet first = resolve_study(point_study(sweep.base, points.front()), registry);
  std::vector<bool> done(points.size(), false);
  std::size_t done_count = 0;
  std::size_t mismatched = 0;
  for (std::size_t row = 0; row < points.size(); ++row) {
    const SweepPoint& p = points[row];
    table.set(row, "point", double(p.index), "1");
    for (const auto& [key, value] : p.values) {
      // A swept key that is also the name of a results group ("fits", "heap", ...) or a column
      // of the table gets its own group, so neither hides the other.
      const std::string column = is_result_name(key) ? "sweep/" + key : key;
      if (value.kind == ConfigNode::Kind::kInt || value.kind == ConfigNode::Kind::kReal)
        table.set(row, column, value.kind == ConfigNode::Kind::kInt ? double(value.integer) : value.real,
                  key == "seed" ? "1" : key_unit(first, key, registry));
      else
        table.set_text(row, column, value.kind == ConfigNode::Kind::kString ? value.string : toml_text(value));
    }
    const auto point_dir = dir / "points" / p.name;
    // The status comes from the files, never from point.json alone: a point is done when its run
    // file exists, is readable and was made with the parameters and engine the sweep gives it.
    std::string status = "missing";
    double wall = std::nan("");
    std::optional<std::string> record;
    try {
      record = read_text_file(point_dir / "point.json", "point record", 1 << 20);
    } catch (const Error&) {
      status = "damaged";  // not a regular file, or far too large for one
    }
    if (record) {
      try {
        const json r = json::parse(*record);
        const std::string said = r.value("status", "missing");
        if (said == "failed" || said == "interrupted") status = said;
        const json w = r.value("wall_time", json());
        if (w.is_number() && std::isfinite(w.get<double>()) && w.get<double>() >= 0) wall = w.get<double>();
      } catch (const json::exception&) {
        status = "damaged";
      }
    }
    std::error_code ec;
    if (std::filesystem::exists(point_dir / "run.h5", ec)) {
      std::string found;
      bool matches = false;
      try {
        const std::string want = resolve_study(point_study(sweep.base, p), registry).to_json();
        matches = run_file_fingerprint(point_dir / "run.h5", &found) == point_fingerprint(want, sweep.engine);
        if (!matches && !quiet) {
          const std::string differ = parameter_differences(want, found);
          std::fprintf(stderr, "warning: sweep point %s: its run.h5 was made with other parameters (%s); left out\n", p.name.c_str(),
                       differ.empty() ? ("not on the sweep's engine " + sweep.engine).c_str() : differ.c_str());
        }
      } catch (const Error& e) {
        if (!quiet) std::fprintf(stderr, "warning: sweep point %s: %s; left out\n", p.name.c_str(), e.what());
      }
      if (!matches) {
        ++mismatched;
        table.set_text(row, "status", "mismatch");
        table.set(row, "wall_time", wall, "s");
        continue;
      }
      // A failed fit leaves the measurements in run.h5: they go into the row, the point stays failed.
      const bool failed_fit = run_has_failed_fit(point_dir / "run.h5");
      status = failed_fit ? "failed" : "done";
      try {
        read_point_results(point_dir / "run.h5", row, table);
        if (!failed_fit) {
          done[row] = true;
          ++done_count;
        }
      } catch (const Error& e) {
        status = "unreadable";
        if (!quiet) std::fprintf(stderr, "warning: sweep point %s: %s\n", p.name.c_str(), e.what());
      }
    }
    table.set_text(row, "status", status);
    table.set(row, "wall_time", wall, "s");
  }
  table.pad();
  if (!quiet)
    std::fprintf(stderr, "collect: %zu of %zu points finished%s\n", done_count, points.size(),
                 mismatched ? (" (" + std::to_string(mismatched) + " hold runs of other parameters: status mismatch)").c_str() : "");

  std::vector<std::filesystem::path> written;
  OutputFile out(dir / "ensemble.h5");
  out.set_attribute("/parameters", "study", sweep.base.path);
  out.set_attribute("/parameters", "study_text", sweep.base.text);
  out.set_attribute("/parameters", "points_done", std::int64_t(done_count));
  out.set_attribute("/parameters", "points", std::int64_t(points.size()));
  std::vector<std::string> names;
  for (const auto& p : points) names.push_back(p.name);
  out.write_strings("/results/point_name", names);
  for (const std::string& name : table.order()) {
    const Column& c = table.at(name);
    // A key path with dots stays one dataset name; a result path with slashes nests like the point's file.
    if (c.text) out.write_strings("/results/" + name, c.texts);
    else out.write("/results/" + name, std::span<const double>(c.numbers), c.unit.empty() ? "?" : c.unit);
  }
  if (done_count == 0) {
    // Nothing to fit or draw: the table (every point's status) is still written, and the command
    // fails with what the points are waiting for instead of a fit's or figure's complaint.
    out.commit();
    write_csv(dir / "ensemble.csv", table);
    std::map<std::string, std::size_t> states;
    for (const std::string& status : table.at("status").texts) ++states[status];
    std::string counts;
    for (const auto& [status, n] : states) counts += (counts.empty() ? "" : ", ") + std::to_string(n) + " " + status;
    throw Error(states.count("failed") ? ErrorCategory::kRuntime : ErrorCategory::kUsage,
                "no point of the sweep in '" + dir.string() + "' has finished (" + counts + "): there is nothing to fit or draw; "
                "the points' status is in " + (dir / "ensemble.csv").string() + "\n  run the sweep (the same `vibroheap run` command "
                "resumes it), then collect again");
  }
  std::vector<Figure> figures;
  std::vector<SummaryEntry> summary;  // the ensemble fits' parameters: `vibroheap summary DIR`
  Progress progress(quiet);

  // [[ensemble_fits]]: a model fitted to result columns across points, or to the pooled analysis
  // tables of every point.
  std::map<std::string, std::string> fit_groups;  // name → /fits/<name>/<model>
  std::map<std::string, std::string> fit_labels;  // name → "name: A = … ± …, …" for the legends
  for (std::size_t i = 0; i < sweep.spec.fits.size(); ++i) {
    const ConfigNode& node = sweep.spec.fits[i];
    const std::string path = "ensemble_fits." + std::to_string(i);
    TableKeys keys(node, path);
    const std::string pool = keys.text("pool", "");
    const ConfigNode* columns = keys.get("columns");
    ConfigNode model_table = node;
    std::erase_if(model_table.table, [](const auto& kv) { return kv.first == "name" || kv.first == "pool" || kv.first == "columns"; });
    Diagnostics problems;
    ParameterSet model = resolve_plugin(model_table, PluginKind::kFittingModel, path, registry, problems);
    const std::string name = keys.text("name", model.type().empty() ? "fit" : model.type() + "_" + std::to_string(i));
    std::vector<std::string> model_keys;
    for (const auto& [k, v] : model_table.table) model_keys.push_back(k);
    keys.finish(model_keys);
    if (!problems.empty()) throw ConfigError(std::move(problems));
    if (pool.empty() == (columns == nullptr))
      refuse(node.where, path + ": give either pool = \"<analysis label>\" (one fit of every point's analysis table) or "
                                "columns = {<model column> = \"<results column>\", ...}",
             {"e.g. columns = {efficiency = \"fits/h_ndt/ndt/efficiency\"} for aggregate"});
    DataTable data;
    if (columns) {
      if (columns->kind != ConfigNode::Kind::kTable) refuse(columns->where, path + ".columns: expected a table {model column = \"results column\"}");
      std::vector<const Column*> sources;
      for (const auto& [model_column, source] : columns->table) {
        if (source.kind != ConfigNode::Kind::kString) refuse(source.where, path + ".columns." + model_column + ": expected a column name in quotes");
        sources.push_back(&require_column(table, source.string, source.where, path));
      }
      std::size_t dropped = 0;
      for (std::size_t r = 0; r < points.size(); ++r) {
        if (!done[r]) continue;
        bool finite = true;
        for (const Column* c : sources) finite = finite && std::isfinite(c->numbers[r]);
        if (!finite) {
          ++dropped;
          continue;
        }
        std::size_t k = 0;
        for (const auto& [model_column, source] : columns->table) {
          const Column& c = *sources[k++];
          data.columns[model_column].push_back(si(c, c.numbers[r]));
          data.units[model_column] = si_unit_of(c.unit);
        }
      }
      if (dropped && !quiet) std::fprintf(stderr, "%s: %zu finished point(s) without a value in its columns are left out\n", name.c_str(), dropped);
    } else {
      // Pooled tables: the model's derived values (v_vib) must be the same at every point.
      for (std::size_t r = 0; r < points.size(); ++r) {
        if (!done[r]) continue;
        const DataTable t = read_analysis_table(dir / "points" / points[r].name / "run.h5", pool);
        for (const auto& [col, values] : t.columns) {
          auto& dst = data.columns[col];
          dst.insert(dst.end(), values.begin(), values.end());
          data.units[col] = t.units.at(col);
        }
      }
      std::vector<DerivedValue> values;
      for (const std::string& col : table.numeric_names()) {
        if (col.rfind("derived/", 0) != 0) continue;
        std::set<double> seen;
        for (std::size_t r = 0; r < points.size(); ++r)
          if (done[r]) seen.insert(table.at(col).numbers[r]);
        if (seen.size() == 1)
          values.push_back({col.substr(8), Value{*seen.begin()}, table.at(col).unit, "the sweep points' common " + col.substr(8)});
        else if (seen.size() > 1)
          values.push_back({col.substr(8), Value{std::nan("")}, table.at(col).unit, "differs between the points"});
      }
      Diagnostics link_problems;
      std::vector<DerivedValue> common;
      for (const auto& v : values) {
        if (!std::isnan(std::get<double>(v.value))) {
          common.push_back(v);
          continue;
        }
        const PluginInfo* info = registry.find(PluginKind::kFittingModel, model.type());
        for (const ParameterSpec& spec : info->parameters.specs())
          if (spec.follows == v.name)
            refuse(node.where, path + ": the pooled points differ in " + v.name + ", which " + model.type() +
                                   " takes as one number",
                   {"pool only points that share it (a sweep over seeds), or fit each point and combine the results with columns = {...}"});
      }
      link_derived_values(model, common, registry, link_problems);
      if (!link_problems.empty()) throw ConfigError(std::move(link_problems));
    }
    if (data.columns.empty() || data.columns.begin()->second.empty())
      refuse(node.where, path + ": no finished point has data for this fit (" + std::to_string(done_count) + " points finished)");
    const FitData fit_data{&data, nullptr, &progress};
    const FitResult r = run_fits({model}, fit_data, name, registry, out, figures, &summary).at(0);
    fit_groups[name] = "/fits/" + name + "/" + model.type();
    // The legend of figures that draw this fit: its free parameters with their 1σ.
    std::string values;
    for (std::size_t k = 0; k < r.names.size(); ++k)
      if (!r.fixed[k]) values += (values.empty() ? ": " : ", ") + r.names[k] + " = " + shown_value(r.value[k], 3) + " ± " + shown_value(r.stddev[k], 2);
    fit_labels[name] = name + values;
  }

  // [[ensemble_figures]]: a result against a swept key (seed means ± 1σ), curves of every point.
  for (std::size_t i = 0; i < sweep.spec.figures.size(); ++i) {
    const ConfigNode& node = sweep.spec.figures[i];
    const std::string path = "ensemble_figures." + std::to_string(i);
    TableKeys keys(node, path);
    const std::string name = keys.text("name", "ensemble_" + std::to_string(i));
    if (const std::string problem = output_name_problem(name); !problem.empty())
      refuse(node.get("name") ? node.get("name")->where : node.where, path + ".name " + problem,
             {"it names the figure's files in DIR/figures: a name, not a path, e.g. name = \"c_vs_vvib\""});
    const std::string x = keys.text("x", ""), y = keys.text("y", "");
    const std::string y_sigma = keys.text("y_sigma", y + "_sigma");
    const double x_scale = keys.real("x_scale", 1.0), y_scale = keys.real("y_scale", 1.0);
    Panel panel{.title = keys.text("title", ""), .xlabel = "", .ylabel = "", .series = {}, .logx = keys.flag("logx"),
                .logy = keys.flag("logy")};
    const ConfigNode* curve = keys.get("curve");
    const ConfigNode* reference = keys.get("reference");
    const std::string fit = keys.text("fit", "");
    panel.xlabel = keys.text("xlabel", "");
    panel.ylabel = keys.text("ylabel", "");
    keys.finish();
    const std::string g = "/ensemble_figures/" + name;
    double x_lo = INFINITY, x_hi = -INFINITY;
    if (!x.empty() || !y.empty()) {
      if (x.empty() || y.empty()) refuse(node.where, path + ": give both x and y (results columns), or neither and a curve");
      const Column& cx = require_column(table, x, node.where, path);
      const Column& cy = require_column(table, y, node.where, path);
      const Column* cs = table.numeric(y_sigma);
      std::vector<double> xs, ys, ss;
      for (std::size_t r = 0; r < points.size(); ++r)
        if (done[r]) {
          xs.push_back(cx.numbers[r]);
          ys.push_back(cy.numbers[r]);
          ss.push_back(cs ? cs->numbers[r] : std::nan(""));
        }
      const Grouped grouped = group_by_x(xs, ys, cs ? &ss : nullptr);
      out.write(g + "/point_x", std::span<const double>(xs), cx.unit);
      out.write(g + "/point_y", std::span<const double>(ys), cy.unit);
      out.write(g + "/x", std::span<const double>(grouped.x), cx.unit);
      out.write(g + "/mean", std::span<const double>(grouped.mean), cy.unit);
      out.write(g + "/err", std::span<const double>(grouped.err), cy.unit);
      out.write(g + "/count", std::span<const double>(grouped.count), "1");
      for (double v : grouped.x) x_lo = std::min(x_lo, v), x_hi = std::max(x_hi, v);
      if (panel.xlabel.empty()) panel.xlabel = axis_label(x, cx.unit, x_scale);
      if (panel.ylabel.empty()) panel.ylabel = axis_label(y, cy.unit, y_scale);
      const bool replicas = std::any_of(grouped.count.begin(), grouped.count.end(), [](double n) { return n > 1; });
      panel.series.push_back({.x = g + "/point_x", .y = g + "/point_y", .label = "each point", .x_scale = x_scale,
                              .y_scale = y_scale, .style = "points", .color = "#999999"});
      panel.series.push_back({.x = g + "/x", .y = g + "/mean", .label = replicas ? "mean ± 1σ of the points at each x" : "± 1σ of each fit",
                              .x_scale = x_scale, .y_scale = y_scale, .style = "errorbar", .color = "#1b9e77", .yerr = g + "/err"});
    }
    if (reference) {
      std::vector<const ConfigNode*> refs;
      if (reference->kind == ConfigNode::Kind::kArray)
        for (const auto& r : reference->array) refs.push_back(&r);
      else refs.push_back(reference);
      for (std::size_t k = 0; k < refs.size(); ++k) {
        if (refs[k]->kind != ConfigNode::Kind::kTable)
          refuse(refs[k]->where, path + ".reference: expected {value = ..., sigma = ..., label = \"...\"}");
        TableKeys ref(*refs[k], path + ".reference");
        const double value = ref.real("value", std::nan("")), sigma = ref.real("sigma", 0.0);
        const std::string label = ref.text("label", "reference");
        ref.finish();
        if (!std::isfinite(value)) refuse(refs[k]->where, path + ".reference: needs value = <number>");
        if (!std::isfinite(x_lo)) refuse(refs[k]->where, path + ".reference: a reference band needs x and y");
        const double pad = x_hi > x_lo ? 0.05 * (x_hi - x_lo) : std::max(1e-12, 0.05 * std::abs(x_lo));
        const std::vector<double> rx{x_lo - pad, x_hi + pad}, ry{value, value}, rs{sigma, sigma};
        const std::string rg = g + "/reference_" + std::to_string(k);
        out.write(rg + "/x", std::span<const double>(rx), "see x");
        out.write(rg + "/y", std::span<const double>(ry), "see y");
        out.write(rg + "/sigma", std::span<const double>(rs), "see y");
        // A band with σ = 0 is a line: its label is the value alone.
        const std::string shown = shown_value(value) + (sigma > 0 ? " ± " + shown_value(sigma) : "");
        panel.series.push_back({.x = rg + "/x", .y = rg + "/y", .label = label.find(shown) == std::string::npos ? label + " " + shown : label,
                                .x_scale = x_scale, .y_scale = y_scale, .style = "band", .color = "#d95f02", .yerr = rg + "/sigma"});
      }
    }
    if (!fit.empty()) {
      auto it = fit_groups.find(fit);
      if (it == fit_groups.end()) {
        std::vector<std::string> known;
        for (const auto& [k, v] : fit_groups) known.push_back(k);
        refuse(node.where, path + ".fit = \"" + fit + "\" is not the name of an [[ensemble_fits]] entry",
               {"ensemble fits: " + (known.empty() ? std::string("(none)") : join(known))});
      }
      panel.series.push_back({.x = it->second + "/curve_x", .y = it->second + "/curve_y", .label = fit_labels.at(fit),
                              .x_scale = x_scale, .y_scale = y_scale, .style = "line", .color = "black"});
    }
    if (curve) {
      if (curve->kind != ConfigNode::Kind::kTable) refuse(curve->where, path + ".curve: expected {x = \"/dataset\", y = \"/dataset\", row = N}");
      TableKeys c(*curve, path + ".curve");
      const std::string cx = c.text("x", ""), cy = c.text("y", "");
      const double row = c.real("row", -1), column = c.real("column", -1);
      const double cxs = c.real("x_scale", 1.0), cys = c.real("y_scale", 1.0);
      const std::string style = c.text("style", "line");
      c.finish();
      if (cx.empty() || cy.empty()) refuse(curve->where, path + ".curve: needs x and y, datasets of each point's run.h5");
      for (std::size_t r = 0; r < points.size(); ++r) {
        if (!done[r]) continue;
        const InputFile in(dir / "points" / points[r].name / "run.h5");
        if (!in.exists(cx) || !in.exists(cy))
          refuse(curve->where, path + ".curve: point " + points[r].name + " has no '" + (in.exists(cx) ? cy : cx) + "'");
        std::vector<std::size_t> shape_x, shape_y;
        std::vector<double> vx = in.read_reals(cx, &shape_x), vy = in.read_reals(cy, &shape_y);
        // A 2-D dataset gives one row (a profile at one time) or one column (h(0, t): column 0 of
        // /profiles/h/value).
        auto pick = [&](std::vector<double>& v, const std::vector<std::size_t>& shape) {
          if (shape.size() != 2) return;
          if (column >= 0) {
            const auto m = static_cast<std::size_t>(column);
            if (m >= shape[1]) refuse(curve->where, path + ".curve.column = " + shown_value(column) + " is past the " + std::to_string(shape[1]) + " columns");
            std::vector<double> picked;
            for (std::size_t i = 0; i < shape[0]; ++i) picked.push_back(v[i * shape[1] + m]);
            v = std::move(picked);
            return;
          }
          const auto n = static_cast<std::size_t>(row < 0 ? 0 : row);
          if (n >= shape[0]) refuse(curve->where, path + ".curve.row = " + shown_value(row) + " is past the " + std::to_string(shape[0]) + " rows");
          v = std::vector<double>(v.begin() + std::ptrdiff_t(n * shape[1]), v.begin() + std::ptrdiff_t((n + 1) * shape[1]));
        };
        pick(vx, shape_x);
        pick(vy, shape_y);
        const std::string cg = g + "/curves/" + points[r].name;
        out.write(cg + "/x", std::span<const double>(vx), in.string_attribute(cx, "unit"));
        out.write(cg + "/y", std::span<const double>(vy), in.string_attribute(cy, "unit"));
        std::string label;
        for (const auto& [key, value] : points[r].values) label += (label.empty() ? "" : ", ") + key + " = " + toml_text(value);
        panel.series.push_back({.x = cg + "/x", .y = cg + "/y", .label = label, .x_scale = cxs, .y_scale = cys, .style = style});
      }
      if (panel.xlabel.empty()) panel.xlabel = cx;
      if (panel.ylabel.empty()) panel.ylabel = cy;
    }
    if (panel.series.empty()) refuse(node.where, path + ": nothing to draw: give x and y, a curve, or both");
    figures.push_back(Figure{.name = name, .title = panel.title.empty() ? name : panel.title, .panels = {panel}});
    figures.back().panels[0].title = "";
  }
  write_summary(out, summary);
  if (!figures.empty()) out.set_attribute("/figures", "spec", figures_to_json(figures));
  out.commit();
  written.push_back(dir / "ensemble.h5");
  write_csv(dir / "ensemble.csv", table);
  written.push_back(dir / "ensemble.csv");
  if (plot && !figures.empty())
    for (const auto& f : plot_run(dir, quiet, 0, "ensemble.h5")) written.push_back(f);
  return written;
}

}  // namespace vibroheap
