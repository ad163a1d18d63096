#include "vibroheap/ensemble/sweep.hpp"

#include <algorithm>
#include <map>

#include "vibroheap/core/fingerprint.hpp"
#include "vibroheap/io/paths.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {

namespace {

[[noreturn]] void fail(const Location& where, std::string message, std::vector<std::string> notes = {}) {
  Diagnostics d;
  d.add(Diagnostic{where, std::move(message), std::move(notes), ErrorCategory::kUsage});
  throw ConfigError(std::move(d));
}

// [sweep] excitation.amplitude = [...] is TOML for sweep → excitation → amplitude; every leaf
// below the reserved keys is one axis named by its dotted path.
void flatten_axes(const ConfigNode& table, const std::string& prefix, std::vector<SweepAxis>& axes) {
  for (const auto& [key, node] : table.table) {
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    if (node.kind == ConfigNode::Kind::kTable) {
      flatten_axes(node, path, axes);
      continue;
    }
    if (node.kind != ConfigNode::Kind::kArray || node.array.empty())
      fail(node.where, "sweep." + path + ": expected an array of the values to sweep, got " + node.kind_str() + " " + node.value_str(),
           {"example: [sweep] excitation.amplitude = [0.03, 0.04, 0.05]"});
    axes.push_back(SweepAxis{path, node.array, node.key_where});
  }
}

// --sweep KEY=V1,V2,...: commas split values except inside brackets, braces or quotes.
SweepAxis parse_command_line_axis(const std::string& text) {
  const Location origin{"--sweep " + text, 0, 0};
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    fail(origin, "expected KEY=V1,V2,...", {"example: --sweep excitation.amplitude=0.03,0.04,0.05"});
  SweepAxis axis{text.substr(0, eq), {}, origin};
  std::string current;
  int depth = 0;
  char quote = 0;
  auto flush = [&] {
    if (current.empty()) fail(origin, "an empty value in '" + text + "'");
    axis.values.push_back(parse_value_text(current, origin));
    current.clear();
  };
  for (char c : text.substr(eq + 1)) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (c == ',' && depth == 0) {
      flush();
      continue;
    }
    current += c;
  }
  flush();
  return axis;
}

std::string sanitised(const std::string& text) {
  std::string out;
  for (char c : text) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+' || c == '_') ? c : '_';
  while (!out.empty() && out.back() == '_') out.pop_back();
  while (!out.empty() && out.front() == '_') out.erase(out.begin());
  return out.size() > 40 ? out.substr(0, 40) : out;
}

// A value as it stands in a point's name: numbers, words and flags as written; a table by its
// `type` (or "table"), an array by its length, each with a short stable hash of the whole value,
// so that names stay readable and two different tables never share one.
std::string value_label(const ConfigNode& value) {
  switch (value.kind) {
    case ConfigNode::Kind::kString: return sanitised(value.string);
    case ConfigNode::Kind::kTable: {
      const ConfigNode* type = value.get("type");
      const std::string head = type && type->kind == ConfigNode::Kind::kString && !sanitised(type->string).empty()
                                   ? sanitised(type->string) : "table";
      return head + "~" + fingerprint(toml_text(value)).substr(0, 6);
    }
    case ConfigNode::Kind::kArray:
      return "list" + std::to_string(value.array.size()) + "~" + fingerprint(toml_text(value)).substr(0, 6);
    default: return sanitised(toml_text(value));
  }
}

// The longest label a point's name carries (a file name may have 255 bytes).
constexpr std::size_t kLongestLabel = 150;

[[noreturn]] void too_many_points(const EnsembleSpec& spec, double count) {
  std::string axes;
  for (const SweepAxis& a : spec.axes) axes += (axes.empty() ? "" : " × ") + std::to_string(a.values.size()) + " (" + a.key + ")";
  if (spec.seeds > 0) axes += (axes.empty() ? "" : " × ") + std::to_string(spec.seeds) + " seeds";
  char shown[32];
  std::snprintf(shown, sizeof shown, "%.4g", count);
  fail(spec.where, std::string("the sweep has ") + shown + " points (" + axes + "); one sweep directory holds at most " +
                       std::to_string(kMostSweepPoints) + " (each point is a directory, a process and a row of the table)",
       {"split it into several sweeps (e.g. one per value of the first axis), or coarsen an axis"});
}

}  // namespace

std::size_t sweep_point_count(const EnsembleSpec& spec) {
  double combos = 1;
  if (spec.mode == EnsembleSpec::Mode::kZip && !spec.axes.empty()) {
    const std::size_t n = spec.axes.front().values.size();
    for (const SweepAxis& a : spec.axes)
      if (a.values.size() != n)
        fail(a.where, "zip sweep: '" + a.key + "' has " + std::to_string(a.values.size()) + " values but '" + spec.axes.front().key +
                          "' has " + std::to_string(n),
             {"zip runs the axes in lock-step, so every axis needs the same number of values; or use mode = \"grid\""});
    combos = double(n);
  } else {
    for (const SweepAxis& a : spec.axes) combos *= double(a.values.size());
  }
  const double count = combos * double(std::max<std::int64_t>(spec.seeds, 1));
  if (count > double(kMostSweepPoints)) too_many_points(spec, count);
  return static_cast<std::size_t>(count);
}

SweepPoint sweep_point(const EnsembleSpec& spec, std::size_t index) {
  const std::size_t count = sweep_point_count(spec);
  const std::size_t seeds = static_cast<std::size_t>(std::max<std::int64_t>(spec.seeds, 1));
  SweepPoint p;
  p.index = index;
  std::size_t combo = index / seeds;
  if (spec.mode == EnsembleSpec::Mode::kZip) {
    for (const SweepAxis& a : spec.axes) p.values.emplace_back(a.key, a.values[combo]);
  } else {
    // Mixed radix, the first axis the most significant digit (it varies slowest).
    std::vector<std::size_t> digit(spec.axes.size());
    for (std::size_t k = spec.axes.size(); k-- > 0;) {
      digit[k] = combo % spec.axes[k].values.size();
      combo /= spec.axes[k].values.size();
    }
    for (std::size_t k = 0; k < spec.axes.size(); ++k) p.values.emplace_back(spec.axes[k].key, spec.axes[k].values[digit[k]]);
  }
  if (spec.seeds > 0) {
    ConfigNode s;
    s.kind = ConfigNode::Kind::kInt;
    s.integer = static_cast<std::int64_t>(index % seeds) + 1;
    s.where = spec.where;
    p.values.emplace_back("seed", s);
  }
  std::string label;
  for (const auto& [key, value] : p.values) label += (label.empty() ? "" : ",") + key + "=" + value_label(value);
  if (label.size() > kLongestLabel) label = label.substr(0, kLongestLabel - 7) + "~" + fingerprint(label).substr(0, 6);
  const int width = count > 1000 ? 5 : 3;
  const std::string number = std::to_string(p.index);
  p.name = std::string(std::max(0, width - int(number.size())), '0') + number + (label.empty() ? "" : "-" + label);
  return p;
}

std::vector<SweepPoint> sweep_points(const EnsembleSpec& spec) {
  const std::size_t count = sweep_point_count(spec);
  std::vector<SweepPoint> points;
  points.reserve(count);
  for (std::size_t i = 0; i < count; ++i) points.push_back(sweep_point(spec, i));
  return points;
}

std::vector<std::string> SweepPoint::assignments() const {
  std::vector<std::string> out;
  for (const auto& [key, value] : values) out.push_back(key + "=" + toml_text(value));
  return out;
}

EnsembleSpec take_ensemble(StudyFile& file, const std::vector<std::string>& command_line_sweeps) {
  EnsembleSpec spec;
  auto& root = file.root.table;
  Diagnostics problems;
  for (auto it = root.begin(); it != root.end();) {
    const auto& [key, node] = *it;
    if (key == "sweep") {
      if (node.kind != ConfigNode::Kind::kTable) fail(node.where, "sweep: expected a table [sweep], got " + node.kind_str());
      spec.where = node.where;
      ConfigNode axes = node;
      axes.table.clear();
      for (const auto& [k, v] : node.table) {
        if (k == "mode") {
          if (v.kind != ConfigNode::Kind::kString || (v.string != "grid" && v.string != "zip"))
            fail(v.where, "sweep.mode = " + v.value_str() + " is not one of \"grid\", \"zip\"",
                 {"grid: every combination of the axes; zip: the axes in lock-step (equal lengths)"});
          spec.mode = v.string == "zip" ? EnsembleSpec::Mode::kZip : EnsembleSpec::Mode::kGrid;
        } else if (k == "seeds") {
          if (v.kind != ConfigNode::Kind::kInt || v.integer < 1 || v.integer > 100000)
            fail(v.where, "sweep.seeds = " + v.value_str() + ": expected an integer 1 … 100000 (every point is run with seed = 1 … seeds)");
          spec.seeds = v.integer;
        } else {
          axes.table.emplace_back(k, v);
        }
      }
      flatten_axes(axes, "", spec.axes);
    } else if (key == "ensemble_fits" || key == "ensemble_figures") {
      if (node.kind != ConfigNode::Kind::kArray)
        fail(node.where, key + ": expected an array of tables [[" + key + "]], got " + node.kind_str());
      for (const ConfigNode& element : node.array) {
        if (element.kind != ConfigNode::Kind::kTable) fail(element.where, key + ": each element must be a table");
        // A figure's name becomes its files' names in DIR/figures: checked before anything runs.
        if (const ConfigNode* name = element.get("name"); key == "ensemble_figures" && name && name->kind == ConfigNode::Kind::kString)
          if (const std::string problem = output_name_problem(name->string); !problem.empty())
            fail(name->where, "ensemble_figures.name " + problem, {"it names the figure's files in DIR/figures: a name, not a path, e.g. name = \"c_vs_vvib\""});
        (key == "ensemble_fits" ? spec.fits : spec.figures).push_back(element);
      }
    } else {
      ++it;
      continue;
    }
    it = root.erase(it);
  }
  for (const auto& text : command_line_sweeps) {
    SweepAxis axis = parse_command_line_axis(text);
    if (!spec.sweeps()) spec.where = axis.where;
    // --sweep replaces a [sweep] axis of the same key: the command line has the last word.
    auto same = std::find_if(spec.axes.begin(), spec.axes.end(), [&](const SweepAxis& a) { return a.key == axis.key; });
    if (same != spec.axes.end()) *same = std::move(axis);
    else spec.axes.push_back(std::move(axis));
  }
  for (const SweepAxis& a : spec.axes)
    if (a.key == "seed" && spec.seeds > 0)
      fail(a.where, "both a 'seed' axis and sweep.seeds: give one of them");
  return spec;
}

StudyFile point_study(const StudyFile& base, const SweepPoint& point) {
  StudyFile f = base;
  for (const auto& [key, value] : point.values) set_study_value(f, key, value, value.where);
  return f;
}

std::string validate_points(const StudyFile& base, const EnsembleSpec& spec, const Registry& registry,
                            const std::function<bool(std::size_t)>& selected,
                            const std::function<void(const SweepPoint&, const ParameterSet&)>& each) {
  // One problem usually repeats in every point (a mistyped key): report it once, naming the points.
  std::vector<std::pair<Diagnostic, std::vector<std::string>>> problems;
  auto add = [&](const Diagnostic& d, const std::string& point) {
    for (auto& [known, names] : problems)
      if (known.message == d.message && known.where.str() == d.where.str()) {
        names.push_back(point);
        return;
      }
    problems.push_back({d, {point}});
  };
  // Points are made one at a time and forgotten (bounded memory for any sweep size). Replicas that
  // differ only in the seed build the same physics: the factories' checks run for the first seed
  // of each point, the others are resolved (every key and constraint) but not built again.
  const std::size_t count = sweep_point_count(spec), seeds = static_cast<std::size_t>(std::max<std::int64_t>(spec.seeds, 1));
  std::size_t checked = 0, built_combination = SIZE_MAX;
  std::string type;
  for (std::size_t i = 0; i < count; ++i) {
    if (selected && !selected(i)) continue;
    ++checked;
    const SweepPoint p = sweep_point(spec, i);
    try {
      const StudyFile file = point_study(base, p);
      const bool first_seed = i / seeds != built_combination;
      const ParameterSet config = first_seed ? validate_study(file, registry) : resolve_study(file, registry);
      if (first_seed) built_combination = i / seeds;
      if (type.empty()) type = config.type();
      if (each) each(p, config);
    } catch (const ConfigError& e) {
      for (const Diagnostic& d : e.diagnostics().items()) add(d, p.name);
    }
  }
  if (problems.empty()) return type;
  Diagnostics all;
  for (auto& [d, names] : problems) {
    std::string which = names.size() == checked ? "every sweep point" : "sweep point" + std::string(names.size() > 1 ? "s " : " ");
    if (names.size() != checked)
      for (std::size_t i = 0; i < names.size() && i < 4; ++i) which += (i ? ", " : "") + names[i];
    if (names.size() > 4 && names.size() != checked) which += " and " + std::to_string(names.size() - 4) + " more";
    Diagnostic located = d;
    located.message = "in " + which + ": " + d.message;
    all.add(std::move(located));
  }
  throw ConfigError(std::move(all));
}

}  // namespace vibroheap
