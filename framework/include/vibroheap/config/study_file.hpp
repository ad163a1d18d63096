#pragma once
// Study files: TOML documents whose tables with a `type` key are plugin instances.
//
// Loading keeps every value's file position; resolution checks the whole tree against the
// registry's schemas and reports every problem at once (ConfigError), each with file:line:col,
// the key path, the plugin, the value and the constraint. Nothing runs until the tree is clean.

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "vibroheap/core/error.hpp"
#include "vibroheap/core/parameters.hpp"
#include "vibroheap/core/registry.hpp"

namespace vibroheap {

class Registry;

// One TOML value with its origin, independent of the TOML library.
struct ConfigNode {
  enum class Kind { kTable, kBool, kInt, kReal, kString, kArray, kOther };
  Kind kind = Kind::kTable;
  Location where;      // the value (a table: its header)
  Location key_where;  // the key naming it, when it is a table entry
  bool boolean = false;
  std::int64_t integer = 0;
  double real = 0;
  std::string string;  // kString; for kOther a rendering (dates)
  std::vector<ConfigNode> array;
  std::vector<std::pair<std::string, ConfigNode>> table;  // in file order

  const ConfigNode* get(const std::string& key) const;
  ConfigNode* get(const std::string& key);
  std::string kind_str() const;  // "string", "table", ...
  std::string value_str() const; // for messages
};

struct StudyFile {
  std::string path;                    // as given by the user
  std::string text;                    // the TOML as read (checkpoints keep it for `resume`)
  ConfigNode root;
  std::vector<std::string> overrides;  // --set assignments in order, recorded in provenance
};

// Throws ConfigError: unreadable file (category kIo), TOML syntax error (kUsage).
StudyFile load_study_file(const std::filesystem::path& path);
// Parses a TOML document held in memory (tests, `validate -`).
StudyFile parse_study_text(const std::string& text, const std::string& name);

// Applies `key.path=value`. The value is read as a TOML value; a bare word that is not one is
// taken as a string, so `--set excitation.type=sinusoidal` works without shell quoting.
void apply_override(StudyFile& study, const std::string& assignment);
// The same with the value already parsed; recorded in `overrides` as key=<toml_text(value)>.
void set_study_value(StudyFile& study, const std::string& key_path, ConfigNode value, const Location& origin);
// A value as --set reads it (TOML; a bare word is a string), located at `origin`.
ConfigNode parse_value_text(const std::string& text, const Location& origin);
// TOML text of a value that reads back to the same value (reals: the shortest exact decimal).
std::string toml_text(const ConfigNode& node);

// Checks the whole tree against the registry; throws ConfigError listing every problem.
ParameterSet resolve_study(const StudyFile& study, const Registry& registry);
// Derived values: what the study implies for its followers (the excitation's v_vib, shared study
// parameters), already linked by resolve_study; run files keep them for `vibroheap fit`.
std::vector<DerivedValue> derived_values(const ParameterSet& study, const Registry& registry);
// Links the followers in `tree` to `values` (defaults filled, strict contradictions reported).
void link_derived_values(ParameterSet& tree, const std::vector<DerivedValue>& values, const Registry& registry,
                         Diagnostics& out);
// Resolves one plugin table of the given kind (tests and `fit` use it for non-study roots).
ParameterSet resolve_plugin(const ConfigNode& table, PluginKind kind, const std::string& path,
                            const Registry& registry, Diagnostics& out);

}  // namespace vibroheap
