#pragma once
// One registry, many kinds (docs/architecture.md §Registry).
//
// The application owns a Registry and fills it by calling each plugin folder's explicit
// registration function (`register_excitations`, ...), each of which calls one
// `register_<kind>_<name>(Registry&)` per plugin, listed by hand in that folder's register.cpp.
// Nothing self-registers from static initialisers: those are silently dropped by the linker from
// static libraries. A test builds its own Registry with only the plugins it needs.

#include <any>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vibroheap/core/parameters.hpp"

namespace vibroheap {

class Registry;

// What a factory may use besides its own parameters: the registry (to build nested plugins) and
// the run's master seed (random plugins derive their streams from it and their key path).
struct PluginContext {
  const Registry& registry;
  std::uint64_t seed = 1;
};

// A value one plugin implies for others of the same study (docs/architecture.md, "Derived
// values"), e.g. an excitation's v_vib for the fits: `value` in `unit`, `origin` says how it follows.
struct DerivedValue {
  std::string name;
  Value value;
  std::string unit;
  std::string origin;
};

template <class Interface>
using Factory = std::function<std::unique_ptr<Interface>(const ParameterSet&, const PluginContext&)>;

struct PluginInfo {
  PluginKind kind = PluginKind::kStudy;
  std::string name;
  std::string summary;      // one line, for `vibroheap list`
  std::string doc;          // the law or method, assumptions, reference; printed by `describe`
  std::string source_file;  // checkout-relative path, named in errors
  Schema parameters;
  // Rules that involve several parameters ("exactly one of a, b"); called after each value was
  // checked against its own schema entry. Problems go into `out` via value_problem().
  std::function<void(const ParameterSet&, Diagnostics& out)> check = {};
  std::any factory = {};  // Factory<Interface> for the kind's interface
  // The values this plugin implies for others (filled for every plugin of a kind whose interface
  // has a static derived_values(const Interface&), e.g. every excitation's v_vib).
  std::function<std::vector<DerivedValue>(const ParameterSet&, const PluginContext&)> derived = {};
};

class Registry {
 public:
  // Throws Error (usage) when kind/name is already registered, naming both source files.
  template <class Interface>
  void add(PluginInfo info, Factory<Interface> factory) {
    info.kind = Interface::kKind;
    // Parameters every plugin of a kind takes (every fitting model's `analyses`).
    if constexpr (requires(Schema& s) { Interface::add_kind_parameters(s); }) Interface::add_kind_parameters(info.parameters);
    if constexpr (requires(const Interface& i) { Interface::derived_values(i); }) {
      info.derived = [factory](const ParameterSet& p, const PluginContext& ctx) {
        return Interface::derived_values(*factory(p, ctx));
      };
    }
    info.factory = std::move(factory);
    insert(std::move(info));
  }

  const PluginInfo* find(PluginKind kind, const std::string& name) const;
  // Takes a plugin out again (a transport law defined in Python and defined anew when its notebook
  // cell runs again); false when there was none.
  bool remove(PluginKind kind, const std::string& name) { return plugins_[kind].erase(name) > 0; }
  std::vector<const PluginInfo*> list(PluginKind kind) const;  // sorted by name
  std::vector<std::string> names(PluginKind kind) const;

  // Builds the plugin a resolved ParameterSet describes.
  template <class Interface>
  std::unique_ptr<Interface> create(const ParameterSet& params, std::uint64_t seed) const {
    const PluginInfo& info = get(Interface::kKind, params.type());
    return std::any_cast<const Factory<Interface>&>(info.factory)(params, PluginContext{*this, seed});
  }

 private:
  void insert(PluginInfo info);
  const PluginInfo& get(PluginKind kind, const std::string& name) const;
  std::map<PluginKind, std::map<std::string, PluginInfo>> plugins_;
};

// Deterministic 64-bit stream id from the run's seed and a plugin's key path, so that two random
// plugins in one study never share a stream and renaming nothing changes no result.
std::uint64_t derive_seed(std::uint64_t seed, const std::string& key_path);

}  // namespace vibroheap

// Opens the definition of a plugin's registration function. Use exactly once per plugin file, at
// its end, and add `VIBROHEAP_REGISTER(kind, name);` to the folder's register.cpp:
//
//   VIBROHEAP_PLUGIN(excitation, sinusoidal) {
//     registry.add<Excitation>(PluginInfo{...}, factory);
//   }
#define VIBROHEAP_PLUGIN(kind, name) void register_##kind##_##name(::vibroheap::Registry& registry)
