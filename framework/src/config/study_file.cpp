#include "vibroheap/config/study_file.hpp"
#include "vibroheap/io/paths.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <fstream>
#include <map>
#include <iterator>
#include <limits>
#include <sstream>
#include <toml.hpp>

#include "vibroheap/core/registry.hpp"

namespace vibroheap {

using TomlValue = toml::basic_value<toml::discard_comments, std::map, std::vector>;

const ConfigNode* ConfigNode::get(const std::string& key) const {
  for (const auto& [k, v] : table)
    if (k == key) return &v;
  return nullptr;
}
ConfigNode* ConfigNode::get(const std::string& key) {
  for (auto& [k, v] : table)
    if (k == key) return &v;
  return nullptr;
}

std::string ConfigNode::kind_str() const {
  switch (kind) {
    case Kind::kTable: return "table";
    case Kind::kBool: return "boolean";
    case Kind::kInt: return "integer";
    case Kind::kReal: return "real";
    case Kind::kString: return "string";
    case Kind::kArray: return "array";
    case Kind::kOther: return "date/time";
  }
  return "?";
}

std::string ConfigNode::value_str() const {
  switch (kind) {
    case Kind::kBool: return boolean ? "true" : "false";
    case Kind::kInt: return std::to_string(integer);
    case Kind::kReal: return vibroheap::value_str(Value{real});
    case Kind::kString: return json_quote(string);
    case Kind::kArray: {
      std::string s = "[";
      for (std::size_t i = 0; i < array.size(); ++i) s += (i ? ", " : "") + array[i].value_str();
      return s + "]";
    }
    case Kind::kTable: return "{...}";
    case Kind::kOther: return string;
  }
  return "?";
}

namespace {

Location location_of(const toml::source_location& loc) {
  return Location{loc.file_name(), static_cast<int>(loc.line()), static_cast<int>(loc.column())};
}

// toml11 keeps the position of values, not of keys; find the key on its line so that errors about
// keys point at the key.
Location key_location(const std::string& key, const toml::source_location& value_loc) {
  Location l = location_of(value_loc);
  const std::string& line = value_loc.line_str();
  std::size_t at = line.find(key);
  while (at != std::string::npos) {
    const bool starts = at == 0 || std::string(" \t.[\"'{,").find(line[at - 1]) != std::string::npos;
    const std::size_t end = at + key.size();
    const bool ends = end >= line.size() || std::string(" \t.=]\"'").find(line[end]) != std::string::npos;
    if (starts && ends) break;
    at = line.find(key, at + 1);
  }
  l.column = at == std::string::npos ? 1 : static_cast<int>(at) + 1;
  return l;
}

ConfigNode convert(const TomlValue& v) {
  ConfigNode n;
  n.where = location_of(v.location());
  switch (v.type()) {
    case toml::value_t::boolean: n.kind = ConfigNode::Kind::kBool; n.boolean = v.as_boolean(); break;
    case toml::value_t::integer:
      n.kind = ConfigNode::Kind::kInt;
      n.integer = v.as_integer();
      // toml11 clamps an integer beyond 64 bits to the limit without a word; no value means that.
      if (n.integer == std::numeric_limits<std::int64_t>::max() || n.integer == std::numeric_limits<std::int64_t>::min())
        throw_located(n.where, "integer beyond the 64-bit range (|x| < 9.2e18)",
                      {"a seed or a count must fit in 64 bits; a very large real number needs a decimal point or exponent"});
      break;
    case toml::value_t::floating: n.kind = ConfigNode::Kind::kReal; n.real = v.as_floating(); break;
    case toml::value_t::string: n.kind = ConfigNode::Kind::kString; n.string = v.as_string().str; break;
    case toml::value_t::array:
      n.kind = ConfigNode::Kind::kArray;
      for (const auto& x : v.as_array()) n.array.push_back(convert(x));
      break;
    case toml::value_t::table: {
      n.kind = ConfigNode::Kind::kTable;
      for (const auto& [k, x] : v.as_table()) {
        ConfigNode child = convert(x);
        child.key_where = key_location(k, x.location());
        n.table.emplace_back(k, std::move(child));
      }
      // std::map sorts keys by name; users read files top to bottom.
      std::stable_sort(n.table.begin(), n.table.end(), [](const auto& a, const auto& b) {
        return std::pair(a.second.key_where.line, a.second.key_where.column) <
               std::pair(b.second.key_where.line, b.second.key_where.column);
      });
      break;
    }
    default:
      n.kind = ConfigNode::Kind::kOther;
      n.string = toml::format(v);
      break;
  }
  return n;
}

[[noreturn]] void throw_syntax_error(const toml::syntax_error& e, const std::string& name) {
  Diagnostic d;
  d.where = location_of(e.location());
  if (d.where.file.empty() || d.where.file == "unknown file") d.where.file = name;
  // toml11's text is "[error] toml::parse_x: message\n --> file\n  | caret block". Keep the
  // message and the caret block; drop the internal function name.
  std::string text = e.what();
  std::istringstream lines(text);
  std::string first;
  std::getline(lines, first);
  if (auto colon = first.find(": "); first.rfind("[error] ", 0) == 0 && colon != std::string::npos)
    first = first.substr(colon + 2);
  d.message = "TOML syntax error: " + first;
  for (std::string line; std::getline(lines, line);)
    if (!line.empty()) d.notes.push_back(line);
  d.notes.push_back("hint: TOML reference at https://toml.io; strings need quotes, tables [name]");
  Diagnostics all;
  all.add(std::move(d));
  throw ConfigError(std::move(all));
}

// toml11 parses nested arrays and inline tables recursively; a hostile file nested ten thousand
// deep overflows the stack. No study needs more than a few levels, so refuse before parsing.
constexpr int kMaxNesting = 64;

void check_nesting(const std::string& text, const std::string& name) {
  int depth = 0, line = 1, column = 0;
  char quote = 0;
  bool comment = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    ++column;
    if (c == '\n') {
      ++line;
      column = 0;
      comment = false;
      continue;
    }
    if (comment) continue;
    if (quote) {
      if (c == '\\' && quote == '"') ++i, ++column;
      else if (c == quote) quote = 0;
      continue;
    }
    if (c == '#') comment = true;
    else if (c == '"' || c == '\'') quote = c;
    else if (c == '[' || c == '{') {
      if (++depth > kMaxNesting)
        throw_located(Location{name, line, column},
                      "arrays or inline tables nested deeper than " + std::to_string(kMaxNesting) + " levels",
                      {"a study file needs a few levels at most; check for an unclosed '[' or '{'"});
    } else if (c == ']' || c == '}') {
      depth = std::max(0, depth - 1);
    }
  }
}

StudyFile parse_stream(std::istream& in, const std::string& name) {
  StudyFile study;
  study.path = name;
  study.text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  // Editors on Windows start UTF-8 files with a byte-order mark, which TOML does not allow.
  if (study.text.rfind("\xEF\xBB\xBF", 0) == 0) study.text.erase(0, 3);
  check_nesting(study.text, name);
  std::istringstream again(study.text);
  try {
    study.root = convert(toml::parse<toml::discard_comments, std::map, std::vector>(again, name));
  } catch (const toml::syntax_error& e) {
    throw_syntax_error(e, name);
  }
  study.root.where = Location{name, 1, 1};
  return study;
}

}  // namespace

StudyFile load_study_file(const std::filesystem::path& path) {
  std::error_code kind_ec;
  if (std::filesystem::is_directory(path, kind_ec)) {
    std::string hint = "give the study's TOML file";
    if (std::filesystem::exists(path / "study.toml", kind_ec)) hint = "did you mean '" + (path / "study.toml").string() + "'?";
    else if (std::filesystem::exists(path / "checkpoint.h5", kind_ec)) hint = "a run directory: continue it with `vibroheap resume " + path.string() + "`";
    throw_located(Location{path.string(), 0, 0}, "is a directory, not a study file", {hint}, ErrorCategory::kIo);
  }
  if (std::filesystem::exists(path, kind_ec) && !std::filesystem::is_regular_file(path, kind_ec))
    require_regular_file(path, "study file");  // a FIFO or device would block or never end
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    Diagnostic d;
    d.category = ErrorCategory::kIo;
    std::error_code ec;
    const bool exists = std::filesystem::exists(path, ec);
    d.message = "cannot open study file '" + path.string() + "': " +
                (exists ? "permission denied or not a regular file" : "no such file");
    if (!exists) {
      std::vector<std::string> nearby;
      const auto dir = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
      for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
        if (entry.path().extension() == ".toml") nearby.push_back(entry.path().filename().string());
      if (auto hint = did_you_mean(path.filename().string(), nearby); !hint.empty())
        d.notes.push_back(hint);
      d.notes.push_back("hint: the shipped studies are studies/<name>/study.toml; `vibroheap list study` names them");
    }
    Diagnostics all;
    all.add(std::move(d));
    throw ConfigError(std::move(all));
  }
  return parse_stream(in, path.string());
}

StudyFile parse_study_text(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  return parse_stream(in, name);
}

ConfigNode parse_value_text(const std::string& text, const Location& origin) {
  ConfigNode value;
  try {
    std::istringstream in("value = " + text);
    const auto doc = toml::parse<toml::discard_comments, std::map, std::vector>(in, origin.file);
    value = convert(doc.as_table().at("value"));
  } catch (const toml::syntax_error&) {
    value.kind = ConfigNode::Kind::kString;  // a bare word such as a plugin name
    value.string = text;
  }
  // Positions inside the value count from the start of the assignment's value, not of "value = ".
  const std::function<void(ConfigNode&)> shift = [&](ConfigNode& n) {
    if (n.where.line == 1 && n.where.column > 8) n.where.column -= 8;
    n.where.file = origin.file;
    n.key_where = n.where;
    for (auto& e : n.array) shift(e);
    for (auto& [k, e] : n.table) shift(e);
  };
  shift(value);
  value.where = value.key_where = origin;
  return value;
}

std::string toml_text(const ConfigNode& node) {
  using K = ConfigNode::Kind;
  switch (node.kind) {
    case K::kBool: return node.boolean ? "true" : "false";
    case K::kInt: return std::to_string(node.integer);
    case K::kReal: {
      std::string s = exact_number_str(node.real);
      if (s.find_first_of(".eEna") == std::string::npos) s += ".0";  // stays a TOML float
      return s;
    }
    case K::kString: return json_quote(node.string);
    case K::kArray: {
      std::string s = "[";
      for (std::size_t i = 0; i < node.array.size(); ++i) s += (i ? ", " : "") + toml_text(node.array[i]);
      return s + "]";
    }
    case K::kTable: {
      std::string s = "{";
      for (std::size_t i = 0; i < node.table.size(); ++i)
        s += (i ? ", " : "") + json_quote(node.table[i].first) + " = " + toml_text(node.table[i].second);
      return s + "}";
    }
    case K::kOther: return node.string;
  }
  return "";
}

void apply_override(StudyFile& study, const std::string& assignment) {
  const Location origin{"--set " + assignment, 0, 0};
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    Diagnostics all;
    all.add(Diagnostic{origin, "expected key.path=value", {"example: --set excitation.amplitude=0.05"}, ErrorCategory::kUsage});
    throw ConfigError(std::move(all));
  }
  set_study_value(study, assignment.substr(0, eq), parse_value_text(assignment.substr(eq + 1), origin), origin);
  study.overrides.back() = assignment;
}

void set_study_value(StudyFile& study, const std::string& key_path, ConfigNode value, const Location& origin) {
  auto fail = [&](std::string message, std::vector<std::string> notes = {}) {
    Diagnostics all;
    all.add(Diagnostic{origin, std::move(message), std::move(notes), ErrorCategory::kUsage});
    throw ConfigError(std::move(all));
  };
  value.where = value.key_where = origin;
  const std::string recorded = key_path + "=" + toml_text(value);
  std::vector<std::string> keys;
  for (std::size_t start = 0;;) {
    const auto dot = key_path.find('.', start);
    keys.push_back(key_path.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  ConfigNode* table = &study.root;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (keys[i].empty()) fail("empty key in '" + key_path + "'");
    if (table->kind == ConfigNode::Kind::kArray) {
      // `fits.0.friction`: an element of an array of tables ([[fits]]), counted from 0.
      std::string so_far = keys[0];
      for (std::size_t k = 1; k < i; ++k) so_far += "." + keys[k];
      const bool digits = keys[i].size() < 10 && keys[i].find_first_not_of("0123456789") == std::string::npos;
      const std::size_t index = digits ? std::stoul(keys[i]) : table->array.size();
      if (index >= table->array.size())
        fail("'" + so_far + "' is an array of " + std::to_string(table->array.size()) + " element(s); '" + keys[i] +
                 "' is not an index of it",
             {"address an element by its index from 0, e.g. --set " + so_far + ".0." +
              (i + 1 < keys.size() ? keys[i + 1] : std::string("key")) + "=..."});
      ConfigNode& element = table->array[index];
      if (i + 1 == keys.size()) {
        element = std::move(value);
        break;
      }
      if (element.kind != ConfigNode::Kind::kTable)
        fail("'" + so_far + "." + keys[i] + "' is a " + element.kind_str() + ", not a table, so '" + key_path + "' cannot be set");
      table = &element;
      continue;
    }
    ConfigNode* next = table->get(keys[i]);
    if (i + 1 == keys.size()) {
      if (next) {
        *next = std::move(value);
      } else {
        table->table.emplace_back(keys[i], std::move(value));
      }
      break;
    }
    if (!next) {
      if (keys[i + 1].find_first_not_of("0123456789") == std::string::npos)
        fail("'" + keys[i] + "' is not in the study file, so '" + key_path + "' addresses an element that does not exist",
             {"write the array of tables in the file first, e.g. [[" + keys[i] + "]] with its type"});
      ConfigNode t;
      t.where = t.key_where = origin;
      table->table.emplace_back(keys[i], std::move(t));
      next = &table->table.back().second;
    } else if (next->kind == ConfigNode::Kind::kArray && i + 1 < keys.size() &&
               keys[i + 1].find_first_not_of("0123456789") == std::string::npos) {
      // an index follows: handled at the top of the next round
    } else if (next->kind != ConfigNode::Kind::kTable) {
      fail("'" + keys[i] + "' is " + (next->kind == ConfigNode::Kind::kArray ? "an " : "a ") + next->kind_str() +
               ", not a table, so '" + key_path + "' cannot be set",
           next->kind == ConfigNode::Kind::kArray
               ? std::vector<std::string>{"address an element by its index from 0: --set " + keys[i] + ".0." +
                                          keys[i + 1 < keys.size() ? i + 1 : i] + "=..."}
               : std::vector<std::string>{});
    }
    table = next;
  }
  study.overrides.push_back(recorded);
}

namespace {

std::string plugin_note(const PluginInfo& info) {
  return "in " + kind_name(info.kind) + " '" + info.name + "' (" + info.source_file + ")";
}

std::string expected_str(const ParameterSpec& spec) {
  switch (spec.type) {
    case ParamType::kBool: return "true or false";
    case ParamType::kInt: return "an integer" + (spec.unit == "1" ? "" : " (" + spec.unit + ")");
    case ParamType::kReal: return "a number" + (spec.unit == "1" ? "" : " (" + spec.unit + ")");
    case ParamType::kString: return spec.lists_names ? "names: a string \"a, b\" or an array [\"a\", \"b\"]" : "a string";
    case ParamType::kChoice: {
      std::vector<std::string> quoted;
      for (const auto& c : spec.choices) quoted.push_back(json_quote(c));
      return "one of " + join(quoted);
    }
    case ParamType::kRealList: return "an array of numbers" + (spec.unit == "1" ? "" : " (" + spec.unit + ")");
    case ParamType::kPlugin: return "a table with type = <" + kind_name(spec.plugin_kind) + " name>";
    case ParamType::kPluginList: return "an array of tables [[" + spec.name + "]], each with type = <" + kind_name(spec.plugin_kind) + " name>";
  }
  return "?";
}

// Converts one present value against its spec, or reports why it cannot.
std::optional<Value> convert_value(const ConfigNode& node, const ParameterSpec& spec, const std::string& key_path,
                                   const PluginInfo& info, Diagnostics& out) {
  auto wrong_type = [&] {
    out.add(Diagnostic{node.where,
                       key_path + ": expected " + expected_str(spec) + ", got " + node.kind_str() + " " + node.value_str(),
                       {plugin_note(info), "doc: " + spec.doc}});
    return std::nullopt;
  };
  auto out_of_range = [&](double x) -> bool {
    const bool finite_enough = std::isfinite(x) || (spec.infinite_allowed && !std::isnan(x));
    if (finite_enough && spec.range.contains(x)) return false;
    std::string msg = key_path + " = " + vibroheap::value_str(Value{x}) + " violates " + spec.range.str(spec.name);
    const std::string constraint = spec.range.unbounded() ? "" : "; the constraint is " + spec.range.str(spec.name);
    if (std::isnan(x)) msg = key_path + " = nan is not a number" + constraint;
    else if (!finite_enough) msg = key_path + " = " + vibroheap::value_str(Value{x}) + " is not a finite number" + constraint;
    out.add(Diagnostic{node.where, msg, {plugin_note(info), "doc: " + spec.doc + " [" + spec.unit + "]"}});
    return true;
  };
  using K = ConfigNode::Kind;
  switch (spec.type) {
    case ParamType::kBool:
      if (node.kind != K::kBool) return wrong_type();
      return Value{node.boolean};
    case ParamType::kInt: {
      std::int64_t v = 0;
      if (node.kind == K::kInt) {
        v = node.integer;
      } else if (node.kind == K::kReal && std::isfinite(node.real) && std::floor(node.real) == node.real &&
                 std::abs(node.real) < 9.0e15) {
        v = static_cast<std::int64_t>(node.real);  // `steps = 1e5` is what people write
      } else {
        return wrong_type();
      }
      if (out_of_range(static_cast<double>(v))) return std::nullopt;
      return Value{v};
    }
    case ParamType::kReal: {
      double v = 0;
      if (node.kind == K::kInt) v = static_cast<double>(node.integer);
      else if (node.kind == K::kReal) v = node.real;
      else return wrong_type();
      if (out_of_range(v)) return std::nullopt;
      return Value{v};
    }
    case ParamType::kString:
      if (spec.lists_names && node.kind == K::kArray) {  // ["a", "b"] is "a, b"
        std::string names;
        for (const auto& e : node.array) {
          if (e.kind != K::kString) return wrong_type();
          names += (names.empty() ? "" : ", ") + e.string;
        }
        return Value{names};
      }
      if (node.kind != K::kString) return wrong_type();
      return Value{node.string};
    case ParamType::kChoice: {
      // `dimension = 2` means the choice "2": an integer names a choice spelled as that number.
      const std::string given = node.kind == K::kInt ? std::to_string(node.integer) : node.string;
      if (node.kind != K::kString && node.kind != K::kInt) return wrong_type();
      for (const auto& c : spec.choices)
        if (c == given) return Value{given};
      if (node.kind != K::kString) return wrong_type();
      std::string msg = key_path + " = " + node.value_str() + " is not one of " + join(spec.choices);
      if (auto hint = did_you_mean(node.string, spec.choices); !hint.empty()) msg += "; " + hint;
      out.add(Diagnostic{node.where, msg, {plugin_note(info), "doc: " + spec.doc}});
      return std::nullopt;
    }
    case ParamType::kRealList: {
      if (node.kind != K::kArray) return wrong_type();
      std::vector<double> xs;
      for (const auto& e : node.array) {
        if (e.kind == K::kInt) xs.push_back(static_cast<double>(e.integer));
        else if (e.kind == K::kReal) xs.push_back(e.real);
        else return wrong_type();
        if (out_of_range(xs.back())) return std::nullopt;
      }
      return Value{std::move(xs)};
    }
    case ParamType::kPlugin:
    case ParamType::kPluginList: break;
  }
  return std::nullopt;
}

std::optional<ParameterSet> resolve_table(const ConfigNode* table, Location table_where, PluginKind kind,
                                          const std::string& path, const std::string& default_type,
                                          const Registry& registry, Diagnostics& out) {
  const std::string shown_path = path.empty() ? "type" : path + ".type";
  std::string type = default_type;
  Location type_where = table_where;
  if (table && table->kind != ConfigNode::Kind::kTable) {
    out.add(Diagnostic{table->where,
                       path + ": expected a table with type = <" + kind_name(kind) + " name>, got " +
                           table->kind_str() + " " + table->value_str(),
                       {"available: " + join(registry.names(kind))}});
    return std::nullopt;
  }
  if (const ConfigNode* t = table ? table->get("type") : nullptr) {
    type_where = t->where;
    if (t->kind != ConfigNode::Kind::kString) {
      out.add(Diagnostic{t->where, shown_path + ": expected a " + kind_name(kind) + " name in quotes, got " +
                                       t->kind_str() + " " + t->value_str(),
                         {"available: " + join(registry.names(kind))}});
      return std::nullopt;
    }
    type = t->string;
  }
  if (type.empty()) {
    out.add(Diagnostic{table_where, "missing key '" + shown_path + "': which " + kind_name(kind) + " to use",
                       {"available: " + join(registry.names(kind)),
                        "add: type = \"" + (registry.names(kind).empty() ? std::string("...") : registry.names(kind).front()) + "\""}});
    return std::nullopt;
  }
  const PluginInfo* info = registry.find(kind, type);
  if (!info) {
    std::string msg = "unknown " + kind_name(kind) + " '" + type + "'";
    if (auto hint = did_you_mean(type, registry.names(kind)); !hint.empty()) msg += "; " + hint;
    out.add(Diagnostic{type_where, msg, {"available: " + join(registry.names(kind))}});
    return std::nullopt;
  }

  ParameterSet params(kind, type, path);
  params.set_location(table_where);
  const std::size_t errors_before = out.items().size();
  auto key_path = [&](const std::string& k) { return path.empty() ? k : path + "." + k; };

  if (table) {
    for (const auto& [key, node] : table->table) {
      if (key == "type" || info->parameters.find(key)) continue;
      std::string msg = "unknown key '" + key_path(key) + "' in " + kind_name(kind) + " '" + type + "'";
      if (auto hint = did_you_mean(key, info->parameters.names()); !hint.empty()) msg += "; " + hint;
      std::vector<std::string> notes{"valid keys: " + join(info->parameters.names()), plugin_note(*info)};
      const ConfigNode* typed = table->get("type");
      const bool type_on_command_line =
          typed && (typed->where.file.rfind("--set", 0) == 0 || typed->where.file.rfind("--sweep", 0) == 0);
      if (type_on_command_line && node.where.file != typed->where.file)
        notes.push_back("the type was changed on the command line and the file's other keys stayed; to switch plugins, "
                        "replace the whole table: --set '" + (path.empty() ? std::string("KEY") : path) + "={type = \"" + type + "\"}'");
      out.add(Diagnostic{node.key_where, msg, std::move(notes)});
    }
  }
  for (const ParameterSpec& spec : info->parameters.specs()) {
    const ConfigNode* node = table ? table->get(spec.name) : nullptr;
    if (spec.type == ParamType::kPlugin) {
      Location where = node ? node->where : table_where;
      if (!node && spec.default_plugin.empty() && spec.optional) continue;  // e.g. no [analysis]
      if (!node && spec.default_plugin.empty()) {
        out.add(Diagnostic{table_where, "missing required table '" + key_path(spec.name) + "' (" +
                                            kind_name(spec.plugin_kind) + "): " + spec.doc,
                           {plugin_note(*info), "add: [" + key_path(spec.name) + "] with type = one of " +
                                                    join(registry.names(spec.plugin_kind))}});
        continue;
      }
      if (auto child = resolve_table(node, where, spec.plugin_kind, key_path(spec.name), spec.default_plugin,
                                     registry, out))
        params.set_plugin(spec.name, std::move(*child));
      continue;
    }
    if (spec.type == ParamType::kPluginList) {
      const std::string list_path = key_path(spec.name);
      const std::vector<std::string> defaults = spec.default_every_registered ? registry.names(spec.plugin_kind) : spec.default_plugins;
      if (!node && spec.default_plugin.empty() && defaults.empty() && spec.optional) continue;  // e.g. no [[fits]]
      if (!node && spec.default_plugin.empty() && defaults.empty()) {
        out.add(Diagnostic{table_where, "missing required tables '[[" + list_path + "]]' (" + kind_name(spec.plugin_kind) + "): " + spec.doc,
                           {plugin_note(*info), "add: [[" + list_path + "]] with type = one of " + join(registry.names(spec.plugin_kind))}});
        continue;
      }
      if (node && (node->kind != ConfigNode::Kind::kArray || node->array.empty())) {
        out.add(Diagnostic{node->where, list_path + ": expected " + expected_str(spec) + ", got " + node->kind_str() + " " + node->value_str(),
                           {plugin_note(*info), "example: [[" + list_path + "]]\n    type = \"" +
                                                    (spec.default_plugin.empty() ? std::string("...") : spec.default_plugin) + "\""}});
        continue;
      }
      std::vector<ParameterSet> children;
      bool ok = true;
      // An absent array stands for its default tables (one per name of the defaults).
      const std::size_t count = node ? node->array.size() : std::max<std::size_t>(1, defaults.size());
      for (std::size_t i = 0; i < count; ++i) {
        const ConfigNode* element = node ? &node->array[i] : nullptr;
        const std::string& default_type = !node && !defaults.empty() ? defaults[i] : spec.default_plugin;
        auto child = resolve_table(element, element ? element->where : table_where, spec.plugin_kind,
                                   list_path + "." + std::to_string(i), default_type, registry, out);
        if (child) children.push_back(std::move(*child));
        else ok = false;
      }
      if (ok) params.set_plugins(spec.name, std::move(children));
      continue;
    }
    if (!node) {
      if (spec.default_value) {
        params.set(spec.name, *spec.default_value, {}, spec.unit, spec.range);
      } else if (!spec.required()) {
        params.declare(spec.name, spec.unit, spec.range);
      } else {
        out.add(Diagnostic{table_where,
                           "missing required key '" + key_path(spec.name) + "' (" + type_name(spec.type) +
                               (spec.unit == "1" ? "" : ", " + spec.unit) + "): " + spec.doc,
                           {plugin_note(*info), "add: " + spec.name + " = <" + expected_str(spec) + ">" +
                                                    (spec.constraint_str().empty() ? "" : " with " + spec.constraint_str())}});
      }
      continue;
    }
    if (auto v = convert_value(*node, spec, key_path(spec.name), *info, out))
      params.set(spec.name, std::move(*v), node->where, spec.unit, spec.range);
  }
  if (out.items().size() != errors_before) return std::nullopt;
  if (info->check) {
    Diagnostics local;
    info->check(params, local);
    for (auto d : local.items()) {
      d.notes.push_back(plugin_note(*info));
      out.add(std::move(d));
    }
    if (!local.empty()) return std::nullopt;
  }
  return params;
}

}  // namespace

ParameterSet resolve_plugin(const ConfigNode& table, PluginKind kind, const std::string& path,
                            const Registry& registry, Diagnostics& out) {
  auto p = resolve_table(&table, table.where, kind, path, "", registry, out);
  return p ? std::move(*p) : ParameterSet(kind, "", path);
}

namespace {

struct Provided {
  DerivedValue value;
  bool ambiguous = false;
};

void add_provided(std::map<std::string, Provided>& provided, DerivedValue v) {
  auto [it, fresh] = provided.try_emplace(v.name, Provided{v});
  if (!fresh) it->second.ambiguous = true;  // two plugins imply it: the user says which
}

// What the study and its own plugins imply: shared study parameters and each direct plugin's
// derived values (the excitation's v_vib).
std::map<std::string, Provided> provided_values(const ParameterSet& root, const Registry& registry) {
  std::map<std::string, Provided> provided;
  const PluginInfo* info = registry.find(root.kind(), root.type());
  if (!info) return provided;
  for (const ParameterSpec& spec : info->parameters.specs())
    if (!spec.shares.empty() && root.values().count(spec.name))
      add_provided(provided, {spec.shares, root.values().at(spec.name), spec.unit, "the study's " + spec.name});
  const auto seed = root.values().count("seed") ? static_cast<std::uint64_t>(root.integer("seed")) : 1;
  for (const auto& [name, child] : root.children()) {
    const PluginInfo* child_info = registry.find(child.kind(), child.type());
    if (!child_info || !child_info->derived) continue;
    try {
      for (DerivedValue v : child_info->derived(child, PluginContext{registry, seed})) {
        v.origin += " [" + child.path() + "] (" + child.type() + ")";
        add_provided(provided, std::move(v));
      }
    } catch (const Error&) {
      // the plugin cannot be built: building the study reports why
    }
  }
  return provided;
}

std::optional<Value> convert_unit(const Value& v, const std::string& from, const std::string& to) {
  double factor = 1;
  if (from != to) {
    const auto f = unit_si_factor(from), t = unit_si_factor(to);
    if (!f || !t) return std::nullopt;
    factor = *f / *t;
  }
  if (const auto* d = std::get_if<double>(&v)) return Value{*d * factor};
  if (const auto* xs = std::get_if<std::vector<double>>(&v)) {
    std::vector<double> ys(*xs);
    for (double& y : ys) y *= factor;
    return Value{std::move(ys)};
  }
  return from == to ? std::optional<Value>(v) : std::nullopt;
}

bool agrees(const Value& a, const Value& b) {
  auto close = [](double x, double y) { return std::abs(x - y) <= 1e-6 * std::max(std::abs(x), std::abs(y)); };
  if (a.index() != b.index()) return false;
  if (const auto* x = std::get_if<double>(&a)) return close(*x, std::get<double>(b));
  if (const auto* xs = std::get_if<std::vector<double>>(&a)) {
    const auto& ys = std::get<std::vector<double>>(b);
    if (xs->size() != ys.size()) return false;
    for (std::size_t i = 0; i < xs->size(); ++i)
      if (!close((*xs)[i], ys[i])) return false;
    return true;
  }
  return a == b;
}

void link_tree(ParameterSet& node, const std::map<std::string, Provided>& provided, const Registry& registry,
               Diagnostics& out) {
  if (const PluginInfo* info = registry.find(node.kind(), node.type())) {
    for (const ParameterSpec& spec : info->parameters.specs()) {
      if (spec.follows.empty() || !node.values().count(spec.name)) continue;
      auto it = provided.find(spec.follows);
      if (it == provided.end() || it->second.ambiguous) continue;
      const DerivedValue& d = it->second.value;
      const auto implied = convert_unit(d.value, d.unit, spec.unit);
      if (!implied) continue;
      const std::string shown = value_str(*implied) + (spec.unit == "1" ? "" : " " + spec.unit);
      if (!node.given(spec.name)) {
        node.set(spec.name, *implied, {}, spec.unit, spec.range);
      } else if (spec.follows_strictly && !agrees(node.values().at(spec.name), *implied)) {
        Diagnostic problem = value_problem(node, spec.name, "contradicts the study: " + d.origin + " is " + shown +
                                                                " (more than 1e-6 relative apart)");
        problem.notes.push_back("fix: remove '" + node.key_path(spec.name) + "'; it follows from " + d.origin +
                                " (or change that plugin so that it implies the value you typed)");
        out.add(std::move(problem));
      }
    }
  }
  for (auto& [name, child] : node.children()) link_tree(child, provided, registry, out);
  for (auto& [name, list] : node.lists())
    for (ParameterSet& child : list) link_tree(child, provided, registry, out);
}

}  // namespace

void link_derived_values(ParameterSet& tree, const std::vector<DerivedValue>& values, const Registry& registry,
                         Diagnostics& out) {
  std::map<std::string, Provided> provided;
  for (const auto& v : values) add_provided(provided, v);
  link_tree(tree, provided, registry, out);
}

std::vector<DerivedValue> derived_values(const ParameterSet& study, const Registry& registry) {
  std::vector<DerivedValue> values;
  for (const auto& [name, p] : provided_values(study, registry))
    if (!p.ambiguous) values.push_back(p.value);
  return values;
}

ParameterSet resolve_study(const StudyFile& study, const Registry& registry) {
  Diagnostics out;
  auto params = resolve_table(&study.root, Location{study.path, 1, 1}, PluginKind::kStudy, "", "", registry, out);
  if (!out.empty() || !params) throw ConfigError(std::move(out));
  link_tree(*params, provided_values(*params, registry), registry, out);
  if (!out.empty()) throw ConfigError(std::move(out));
  return std::move(*params);
}

}  // namespace vibroheap
