#include "vibroheap/core/parameters.hpp"
#include "vibroheap/core/json.hpp"
#include "vibroheap/core/units.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace vibroheap {

std::string kind_name(PluginKind kind) {
  switch (kind) {
    case PluginKind::kContactLaw: return "contact_law";
    case PluginKind::kExcitation: return "excitation";
    case PluginKind::kInitialProfile: return "initial_profile";
    case PluginKind::kInitialTerrain: return "initial_terrain";
    case PluginKind::kTransportLaw: return "transport_law";
    case PluginKind::kAnalysis: return "analysis";
    case PluginKind::kFittingModel: return "fitting_model";
    case PluginKind::kMeasurement: return "measurement";
    case PluginKind::kStudy: return "study";
  }
  return "?";
}

std::optional<PluginKind> parse_kind(const std::string& name) {
  for (PluginKind k : kAllPluginKinds)
    if (kind_name(k) == name) return k;
  return std::nullopt;
}

std::string type_name(ParamType type) {
  switch (type) {
    case ParamType::kBool: return "bool";
    case ParamType::kInt: return "integer";
    case ParamType::kReal: return "real";
    case ParamType::kString: return "string";
    case ParamType::kChoice: return "choice";
    case ParamType::kRealList: return "real list";
    case ParamType::kPlugin: return "plugin";
    case ParamType::kPluginList: return "plugin list";
  }
  return "?";
}

namespace {
std::string number_str(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  std::string s = buf;
  // Keep reals recognisable as reals in TOML-like output.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}
std::string bound_str(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}
}  // namespace

bool Range::contains(double x) const {
  if (std::isnan(x)) return false;
  const bool above = lo_open ? x > lo : x >= lo;
  const bool below = hi_open ? x < hi : x <= hi;
  return above && below;
}

bool Range::unbounded() const { return std::isinf(lo) && std::isinf(hi); }

std::string Range::str(const std::string& symbol) const {
  const bool has_lo = !std::isinf(lo), has_hi = !std::isinf(hi);
  const std::string lo_op = lo_open ? " < " : " <= ";
  const std::string hi_op = hi_open ? " < " : " <= ";
  if (has_lo && has_hi) return bound_str(lo) + lo_op + symbol + hi_op + bound_str(hi);
  if (has_lo) return symbol + (lo_open ? " > " : " >= ") + bound_str(lo);
  if (has_hi) return symbol + hi_op + bound_str(hi);
  return "";
}

std::string value_str(const Value& v) {
  struct Visitor {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const { return number_str(d); }
    std::string operator()(const std::string& s) const { return json_quote(s); }
    std::string operator()(const std::vector<double>& xs) const {
      std::string s = "[";
      for (std::size_t i = 0; i < xs.size(); ++i) s += (i ? ", " : "") + number_str(xs[i]);
      return s + "]";
    }
  };
  return std::visit(Visitor{}, v);
}

std::vector<std::string> split_names(const std::string& text) {
  std::vector<std::string> names;
  std::string current;
  for (const char c : text + ",") {
    if (c == ',' || c == ' ' || c == '\t') {
      if (!current.empty()) names.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  return names;
}

std::string ParameterSpec::constraint_str() const {
  if (type == ParamType::kChoice) return "one of " + join(choices);
  if (type == ParamType::kPlugin) return "[" + name + "] table";
  if (type == ParamType::kPluginList) return "[[" + name + "]] tables";
  return range.str(name);
}

std::string ParameterSpec::default_str() const {
  if (type == ParamType::kPlugin || type == ParamType::kPluginList)
  {
    if (default_every_registered) return "every registered " + kind_name(plugin_kind);
    if (!default_plugins.empty()) {
      std::string names;
      for (const auto& n : default_plugins) names += (names.empty() ? "'" : ", '") + n + "'";
      return names;
    }
    return !default_plugin.empty() ? "'" + default_plugin + "'" : optional ? "none" : "required";
  }
  if (default_value) return value_str(*default_value);
  return optional ? "unset" : "required";
}

namespace {
ParameterSpec make_spec(std::string name, ParamType type, std::string unit, std::string doc) {
  ParameterSpec s;
  s.name = std::move(name);
  s.type = type;
  s.unit = std::move(unit);
  s.doc = std::move(doc);
  return s;
}
}  // namespace

ParameterSpec& Schema::add(ParameterSpec spec) {
  specs_.push_back(std::move(spec));
  return specs_.back();
}
ParameterSpec& Schema::real(std::string name, std::string unit, std::string doc) {
  return add(make_spec(std::move(name), ParamType::kReal, std::move(unit), std::move(doc)));
}
ParameterSpec& Schema::integer(std::string name, std::string unit, std::string doc) {
  return add(make_spec(std::move(name), ParamType::kInt, std::move(unit), std::move(doc)));
}
ParameterSpec& Schema::flag(std::string name, std::string doc) {
  return add(make_spec(std::move(name), ParamType::kBool, "1", std::move(doc)));
}
ParameterSpec& Schema::text(std::string name, std::string doc) {
  return add(make_spec(std::move(name), ParamType::kString, "1", std::move(doc)));
}
ParameterSpec& Schema::choice(std::string name, std::vector<std::string> choices, std::string doc) {
  auto& s = add(make_spec(std::move(name), ParamType::kChoice, "1", std::move(doc)));
  s.choices = std::move(choices);
  return s;
}
ParameterSpec& Schema::reals(std::string name, std::string unit, std::string doc) {
  return add(make_spec(std::move(name), ParamType::kRealList, std::move(unit), std::move(doc)));
}
ParameterSpec& Schema::plugin(std::string name, PluginKind kind, std::string doc) {
  auto& s = add(make_spec(std::move(name), ParamType::kPlugin, "1", std::move(doc)));
  s.plugin_kind = kind;
  return s;
}

ParameterSpec& Schema::plugins(std::string name, PluginKind kind, std::string doc) {
  auto& s = add(make_spec(std::move(name), ParamType::kPluginList, "1", std::move(doc)));
  s.plugin_kind = kind;
  return s;
}

const ParameterSpec* Schema::find(const std::string& name) const {
  for (const auto& s : specs_)
    if (s.name == name) return &s;
  return nullptr;
}

std::vector<std::string> Schema::names() const {
  std::vector<std::string> out;
  for (const auto& s : specs_) out.push_back(s.name);
  return out;
}

const Value& ParameterSet::value(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end())
    throw Error(ErrorCategory::kRuntime, "internal: parameter '" + key_path(name) + "' of " +
                                             kind_name(kind_) + " '" + type_ + "' was not resolved");
  return it->second;
}

namespace {
// The SI factor of a value's unit, or nullopt for one without (DEM units, set by hand).
std::optional<double> factor_of(const std::map<std::string, std::string>& units, const std::string& name) {
  auto it = units.find(name);
  if (it == units.end()) return std::nullopt;
  const Unit* u = find_unit(it->second);
  return u ? u->si : std::nullopt;
}
}  // namespace

void ParameterSet::declare(const std::string& name, std::string unit, Range range) {
  units_[name] = std::move(unit);
  ranges_[name] = range;
}

Range ParameterSet::range(const std::string& name) const {
  auto it = ranges_.find(name);
  return it == ranges_.end() ? Range{} : it->second;
}

const std::string& ParameterSet::unit(const std::string& name) const {
  static const std::string kNone;
  auto it = units_.find(name);
  return it == units_.end() ? kNone : it->second;
}

double ParameterSet::real(const std::string& name) const {
  const Value& v = value(name);
  if (const auto f = factor_of(units_, name); f && *f != 1.0)
    throw Error(ErrorCategory::kRuntime, "internal: '" + key_path(name) + "' of " + kind_name(kind_) + " '" + type_ + "' is in " +
                                             unit(name) + ": read it in SI with si(), not real()");
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  return std::get<double>(v);
}

double ParameterSet::si(const std::string& name) const {
  const Value& v = value(name);
  const auto f = factor_of(units_, name);
  if (!f)
    throw Error(ErrorCategory::kRuntime, "internal: '" + key_path(name) + "' of " + kind_name(kind_) + " '" + type_ + "' has unit '" +
                                             unit(name) + "', which has no SI factor: read it with real()");
  const double x = std::holds_alternative<std::int64_t>(v) ? static_cast<double>(std::get<std::int64_t>(v)) : std::get<double>(v);
  return x * *f;
}

std::vector<double> ParameterSet::si_list(const std::string& name) const {
  const auto f = factor_of(units_, name);
  if (!f)
    throw Error(ErrorCategory::kRuntime, "internal: '" + key_path(name) + "' of " + kind_name(kind_) + " '" + type_ + "' has unit '" +
                                             unit(name) + "', which has no SI factor: read it with reals()");
  std::vector<double> out = std::get<std::vector<double>>(value(name));
  for (double& x : out) x *= *f;
  return out;
}

double ParameterSet::as_written(const std::string& name) const {
  const Value& v = value(name);
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  return std::get<double>(v);
}

std::string ParameterSet::shown(const std::string& name) const {
  const std::string& u = unit(name);
  return value_str(value(name)) + (u.empty() || u == "1" ? "" : " " + u);
}
std::int64_t ParameterSet::integer(const std::string& name) const { return std::get<std::int64_t>(value(name)); }
bool ParameterSet::flag(const std::string& name) const { return std::get<bool>(value(name)); }
const std::string& ParameterSet::text(const std::string& name) const { return std::get<std::string>(value(name)); }
const std::vector<double>& ParameterSet::reals(const std::string& name) const {
  if (const auto f = factor_of(units_, name); f && *f != 1.0)
    throw Error(ErrorCategory::kRuntime, "internal: '" + key_path(name) + "' of " + kind_name(kind_) + " '" + type_ + "' is in " +
                                             unit(name) + ": read it in SI with si_list(), not reals()");
  return std::get<std::vector<double>>(value(name));
}
const ParameterSet& ParameterSet::plugin(const std::string& name) const {
  auto it = children_.find(name);
  if (it == children_.end())
    throw Error(ErrorCategory::kRuntime, "internal: plugin parameter '" + key_path(name) + "' was not resolved");
  return it->second;
}
const std::vector<ParameterSet>& ParameterSet::plugins(const std::string& name) const {
  auto it = lists_.find(name);
  if (it == lists_.end())
    throw Error(ErrorCategory::kRuntime, "internal: plugin list '" + key_path(name) + "' was not resolved");
  return it->second;
}

const Location& ParameterSet::where(const std::string& name) const {
  if (auto it = origins_.find(name); it != origins_.end() && !it->second.file.empty()) return it->second;
  if (auto it = children_.find(name); it != children_.end()) return it->second.location();
  return location_;
}

std::string exact_number_str(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  // The shortest decimal that reads back exactly, fixed or scientific, whichever is shorter: 40,
  // not the 4e+01 of %.1g (a sweep point's directory name is made of these).
  char text[40];
  const auto end = std::to_chars(text, text + sizeof text, x).ptr;
  return std::string(text, end);
}

bool ParameterSet::given(const std::string& name) const {
  auto it = origins_.find(name);
  return it != origins_.end() && !it->second.file.empty();
}

std::optional<double> unit_si_factor(const std::string& unit) {
  const Unit* u = find_unit(unit);
  return u ? u->si : std::nullopt;
}

std::string si_unit_of(const std::string& unit) {
  const Unit* u = find_unit(unit);
  return u ? u->si_name : unit;
}

void ParameterSet::set(const std::string& name, Value v, Location where, std::string unit, Range range) {
  values_[name] = std::move(v);
  origins_[name] = std::move(where);
  if (!unit.empty()) units_[name] = std::move(unit);
  if (!range.unbounded()) ranges_[name] = range;
}
void ParameterSet::set_plugin(const std::string& name, ParameterSet child) {
  children_[name] = std::move(child);
}
void ParameterSet::set_plugins(const std::string& name, std::vector<ParameterSet> children) {
  lists_[name] = std::move(children);
}

std::string json_quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

Json value_json(const Value& v) {
  auto number = [](double x) { return std::isfinite(x) ? Json(x) : Json(number_str(x)); };
  if (const auto* d = std::get_if<double>(&v)) return number(*d);
  if (const auto* xs = std::get_if<std::vector<double>>(&v)) {
    Json a = Json::array();
    for (double x : *xs) a.push_back(number(x));
    return a;
  }
  if (const auto* b = std::get_if<bool>(&v)) return *b;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return *i;
  return std::get<std::string>(v);
}

Json parameters_json(const ParameterSet& p) {
  Json j{{"type", p.type()}};
  for (const auto& [name, v] : p.values()) j[name] = value_json(v);
  for (const auto& [name, child] : p.children()) j[name] = parameters_json(child);
  for (const auto& [name, list] : p.lists()) {
    Json a = Json::array();
    for (const ParameterSet& element : list) a.push_back(parameters_json(element));
    j[name] = std::move(a);
  }
  return j;
}

std::string ParameterSet::to_json() const { return parameters_json(*this).dump(); }

Diagnostic value_problem(const ParameterSet& params, const std::string& name, std::string message,
                         ErrorCategory category) {
  Diagnostic d;
  d.where = params.where(name);
  d.category = category;
  std::string shown;
  if (auto it = params.values().find(name); it != params.values().end()) shown = " = " + value_str(it->second);
  d.message = params.key_path(name) + shown + ": " + std::move(message);
  return d;
}

}  // namespace vibroheap

namespace vibroheap {
std::string study_relative_path(const ParameterSet& params, const std::string& name) {
  const std::filesystem::path given = params.text(name);
  const std::string& origin = params.where(name).file;
  if (given.is_absolute() || origin.empty() || origin.rfind("--set", 0) == 0) return given.string();
  return (std::filesystem::path(origin).parent_path() / given).lexically_normal().string();
}
}  // namespace vibroheap
