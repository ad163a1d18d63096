#pragma once
// Parameters are data: every plugin declares a schema of named, typed, unit-carrying, documented
// parameters with a default (or "required") and a printable constraint. The schema drives
// `vibroheap describe`, study-file validation, the resolved config stored in every HDF5 file and,
// for fitted parameters, the Ceres bounds.

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "vibroheap/core/error.hpp"

namespace vibroheap {

enum class PluginKind {
  kContactLaw, kExcitation, kInitialProfile, kInitialTerrain, kTransportLaw, kAnalysis, kFittingModel, kMeasurement, kStudy
};
inline constexpr PluginKind kAllPluginKinds[] = {PluginKind::kContactLaw,     PluginKind::kExcitation,
                                                 PluginKind::kInitialProfile, PluginKind::kInitialTerrain,
                                                 PluginKind::kTransportLaw,   PluginKind::kAnalysis,
                                                 PluginKind::kFittingModel,   PluginKind::kMeasurement,
                                                 PluginKind::kStudy};
std::string kind_name(PluginKind kind);  // "contact_law", ...
std::optional<PluginKind> parse_kind(const std::string& name);

enum class ParamType { kBool, kInt, kReal, kString, kChoice, kRealList, kPlugin, kPluginList };
std::string type_name(ParamType type);

// A numeric interval with open or closed ends, printed the way users write constraints.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  bool contains(double x) const;
  bool unbounded() const;
  // "> 0", ">= 0", "0 < x <= 1", "" when unbounded; `symbol` names the quantity.
  std::string str(const std::string& symbol = "x") const;
};

// Scalar values a parameter can hold once resolved. Plugin-valued parameters live in
// ParameterSet::children instead.
using Value = std::variant<bool, std::int64_t, double, std::string, std::vector<double>>;
std::string value_str(const Value& v);  // TOML-like rendering for messages and `describe`
std::string exact_number_str(double x);  // the shortest decimal that reads back to the same double

struct ParameterSpec {
  std::string name;
  ParamType type = ParamType::kReal;
  std::string unit = "1";   // "1" for dimensionless; see docs/architecture.md for the vocabulary
  std::string doc;
  std::optional<Value> default_value;
  bool optional = false;     // may stay unset with no default (checked by the plugin's own rule)
  Range range;
  bool infinite_allowed = false;     // kReal/kRealList: ±inf is a meaningful value (never NaN)
  bool lists_names = false;          // kString: a list of names, a string or an array of strings (names_list())
  std::vector<std::string> choices;  // kChoice
  PluginKind plugin_kind = PluginKind::kStudy;  // kPlugin, kPluginList: the kind of nested plugin
  std::string default_plugin;                   // used when the table (or array of tables) is absent
  std::vector<std::string> default_plugins;     // kPluginList: the tables an absent array stands for
  bool default_every_registered = false;        // kPluginList: an absent array stands for one table of
                                                // every registered plugin of plugin_kind (a new one joins by registering)
  // Derived values (docs/architecture.md, "Derived values"): a parameter that `follows` a quantity
  // takes it from the study when the study provides it (a fit's v_vib from the study's excitation);
  // a strict follower refuses a typed value that contradicts it. A study parameter that `shares`
  // its value provides it under that name to every follower in the study.
  std::string follows, shares;
  bool follows_strictly = false;

  bool required() const {
    const bool is_plugin = type == ParamType::kPlugin || type == ParamType::kPluginList;
    return is_plugin ? default_plugin.empty() && default_plugins.empty() && !default_every_registered && !optional
                     : !default_value && !optional;
  }
  std::string constraint_str() const;  // range or choices, "" when unconstrained
  std::string default_str() const;     // "required", "unset", or the default value

  // Fluent setters used in plugin declarations.
  ParameterSpec& defaults(Value v) { default_value = std::move(v); return *this; }
  ParameterSpec& unset_by_default() { optional = true; return *this; }
  // kString: names, written as one string ("a, b") or an array of strings (["a", "b"]); read with
  // split_names().
  ParameterSpec& names_list() { lists_names = true; return *this; }
  ParameterSpec& greater_than(double x) { range.lo = x; range.lo_open = true; return *this; }
  ParameterSpec& at_least(double x) { range.lo = x; range.lo_open = false; return *this; }
  ParameterSpec& less_than(double x) { range.hi = x; range.hi_open = true; return *this; }
  ParameterSpec& at_most(double x) { range.hi = x; range.hi_open = false; return *this; }
  // Every real parameter is finite unless its schema says that infinity means something.
  ParameterSpec& allow_infinite() { infinite_allowed = true; return *this; }
  ParameterSpec& follow(std::string quantity, bool strict) {
    follows = std::move(quantity);
    follows_strictly = strict;
    return *this;
  }
  ParameterSpec& share_as(std::string quantity) { shares = std::move(quantity); return *this; }
};

class Schema {
 public:
  ParameterSpec& real(std::string name, std::string unit, std::string doc);
  ParameterSpec& integer(std::string name, std::string unit, std::string doc);
  ParameterSpec& flag(std::string name, std::string doc);
  ParameterSpec& text(std::string name, std::string doc);
  ParameterSpec& choice(std::string name, std::vector<std::string> choices, std::string doc);
  ParameterSpec& reals(std::string name, std::string unit, std::string doc);
  ParameterSpec& plugin(std::string name, PluginKind kind, std::string doc);
  // A TOML array of tables ([[name]]), each a plugin of `kind`: several laws compared in one run.
  ParameterSpec& plugins(std::string name, PluginKind kind, std::string doc);

  const std::vector<ParameterSpec>& specs() const { return specs_; }
  const ParameterSpec* find(const std::string& name) const;
  std::vector<std::string> names() const;

 private:
  ParameterSpec& add(ParameterSpec spec);
  std::vector<ParameterSpec> specs_;
};

// The resolved parameters of one plugin instance: every schema entry has its value (given or
// default), each value remembers where it came from so later physics checks can point at it.
class ParameterSet {
 public:
  ParameterSet() = default;
  ParameterSet(PluginKind kind, std::string type, std::string path)
      : kind_(kind), type_(std::move(type)), path_(std::move(path)) {}

  PluginKind kind() const { return kind_; }
  const std::string& type() const { return type_; }
  // Dotted key path of this table in the study file ("" for the root, "excitation", ...).
  const std::string& path() const { return path_; }
  std::string key_path(const std::string& name) const { return path_.empty() ? name : path_ + "." + name; }
  const Location& location() const { return location_; }
  void set_location(Location loc) { location_ = std::move(loc); }

  bool has(const std::string& name) const {
    return values_.count(name) || children_.count(name) || lists_.count(name);
  }
  // Numbers in their schema unit: real() and reals() refuse (internal error) a parameter whose
  // unit has an SI factor other than 1 ("mm", "mm/s"), which is read with si() and si_list();
  // shown() gives any value as written, for messages.
  double real(const std::string& name) const;
  double si(const std::string& name) const;
  std::vector<double> si_list(const std::string& name) const;
  std::string shown(const std::string& name) const;  // "0.04 mm"
  // The number as written, in its schema unit: for a fitted parameter, which a model solves for in
  // the unit its result reports (K_d in mm²/s), never for physics.
  double as_written(const std::string& name) const;
  const std::string& unit(const std::string& name) const;  // the schema's unit ("" if set by hand)
  // The schema's constraint on a number (unbounded if set by hand): a fitted parameter's bounds.
  Range range(const std::string& name) const;
  std::int64_t integer(const std::string& name) const;
  bool flag(const std::string& name) const;
  const std::string& text(const std::string& name) const;  // kString and kChoice
  const std::vector<double>& reals(const std::string& name) const;
  const ParameterSet& plugin(const std::string& name) const;
  const std::vector<ParameterSet>& plugins(const std::string& name) const;
  const Location& where(const std::string& name) const;  // the value's origin, or the table's
  // True when the value was written in the study file or on the command line (not a default).
  bool given(const std::string& name) const;

  void set(const std::string& name, Value v, Location where = {}, std::string unit = "", Range range = {});
  // An optional parameter left unset: its unit and constraint are still known (a fit's bounds).
  void declare(const std::string& name, std::string unit, Range range);
  void set_plugin(const std::string& name, ParameterSet child);
  void set_plugins(const std::string& name, std::vector<ParameterSet> children);

  const std::map<std::string, Value>& values() const { return values_; }
  const std::map<std::string, ParameterSet>& children() const { return children_; }
  const std::map<std::string, std::vector<ParameterSet>>& lists() const { return lists_; }
  // Mutable access for the resolution's linking pass.
  std::map<std::string, ParameterSet>& children() { return children_; }
  std::map<std::string, std::vector<ParameterSet>>& lists() { return lists_; }

  // {"type": ..., key: value, ...} with nested plugins as objects: the resolved config stored in
  // every output file.
  std::string to_json() const;

 private:
  const Value& value(const std::string& name) const;

  PluginKind kind_ = PluginKind::kStudy;
  std::string type_;
  std::string path_;
  Location location_;
  std::map<std::string, Value> values_;
  std::map<std::string, Location> origins_;
  std::map<std::string, std::string> units_;
  std::map<std::string, Range> ranges_;
  std::map<std::string, ParameterSet> children_;
  std::map<std::string, std::vector<ParameterSet>> lists_;
};

// A physics-validation diagnostic pointing at the value that causes it, for plugin factories and
// `check` rules: "error: study.toml:12:13: <key> = <value>: <message>".
Diagnostic value_problem(const ParameterSet& params, const std::string& name, std::string message,
                         ErrorCategory category = ErrorCategory::kUsage);

std::string json_quote(const std::string& s);

// The names of a text parameter that lists several ("diffusivity, critical_slope"): split at
// commas and white space, empty ones dropped.
std::vector<std::string> split_names(const std::string& text);

// SI factor of a schema unit ("mm" → 1e-3, "mm/s" → 1e-3, "1" → 1); nullopt for a unit that has
// no plain factor.
std::optional<double> unit_si_factor(const std::string& unit);
std::string si_unit_of(const std::string& unit);  // "mm/s" → "m/s"; an unknown unit is returned as is

// A path given in a study file is relative to that file's directory (so a shipped study finds its
// data wherever vibroheap runs); one given with --set is relative to the working directory.
std::string study_relative_path(const ParameterSet& params, const std::string& name);

}  // namespace vibroheap
