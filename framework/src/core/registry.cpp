#include "vibroheap/core/registry.hpp"
#include "vibroheap/core/units.hpp"

namespace vibroheap {

void Registry::insert(PluginInfo info) {
  auto& by_name = plugins_[info.kind];
  if (auto it = by_name.find(info.name); it != by_name.end()) {
    throw Error(ErrorCategory::kUsage, "duplicate " + kind_name(info.kind) + " '" + info.name +
                                           "': registered by " + it->second.source_file + " and by " +
                                           info.source_file + "; rename one of them");
  }
  // A unit outside the vocabulary would be a label that converts nothing: refuse it here, where
  // the plugin is registered, so a new plugin fails its first test run, not a user's run.
  for (const ParameterSpec& spec : info.parameters.specs()) {
    if (spec.type == ParamType::kPlugin || spec.type == ParamType::kPluginList || find_unit(spec.unit)) continue;
    std::string msg = kind_name(info.kind) + " '" + info.name + "' (" + info.source_file + "): parameter '" + spec.name +
                      "' has unit '" + spec.unit + "', which is not in the unit vocabulary";
    auto plain = [](std::string u) {  // "mm2/s" is "mm^2/s" written without the caret
      std::erase(u, '^');
      return u;
    };
    std::string hint = did_you_mean(spec.unit, unit_names());
    for (const std::string& known : unit_names())
      if (plain(known) == plain(spec.unit)) hint = "did you mean '" + known + "'?";
    if (!hint.empty()) msg += "; " + hint;
    throw Error(ErrorCategory::kUsage, msg + "\n  units: " + join(unit_names()) + " (framework/src/core/units.cpp)");
  }
  std::string name = info.name;
  by_name.emplace(std::move(name), std::move(info));
}

const PluginInfo* Registry::find(PluginKind kind, const std::string& name) const {
  auto k = plugins_.find(kind);
  if (k == plugins_.end()) return nullptr;
  auto it = k->second.find(name);
  return it == k->second.end() ? nullptr : &it->second;
}

const PluginInfo& Registry::get(PluginKind kind, const std::string& name) const {
  if (const PluginInfo* info = find(kind, name)) return *info;
  std::string msg = "unknown " + kind_name(kind) + " '" + name + "'";
  if (auto hint = did_you_mean(name, names(kind)); !hint.empty()) msg += "; " + hint;
  throw Error(ErrorCategory::kUsage, msg + "\n  available: " + join(names(kind)));
}

std::vector<const PluginInfo*> Registry::list(PluginKind kind) const {
  std::vector<const PluginInfo*> out;
  if (auto k = plugins_.find(kind); k != plugins_.end())
    for (const auto& [name, info] : k->second) out.push_back(&info);
  return out;
}

std::vector<std::string> Registry::names(PluginKind kind) const {
  std::vector<std::string> out;
  for (const auto* info : list(kind)) out.push_back(info->name);
  return out;
}

std::uint64_t derive_seed(std::uint64_t seed, const std::string& key_path) {
  // FNV-1a over the key path, mixed with the seed by splitmix64's finaliser.
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : key_path) h = (h ^ c) * 1099511628211ull;
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ull * (h | 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

}  // namespace vibroheap
