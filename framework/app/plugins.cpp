#include "vibroheap/app/plugins.hpp"

#include "vibroheap/core/units.hpp"
#include "vibroheap/core/version.hpp"

namespace vibroheap {

Registry make_registry() {
  Registry registry;
  register_contact_laws(registry);
  register_excitations(registry);
  register_initial_profiles(registry);
  register_initial_terrains(registry);
  register_transport_laws(registry);
  register_analyses(registry);
  register_fitting_models(registry);
  register_measurements(registry);
  register_studies(registry);
  return registry;
}

std::string type_shown(const ParameterSpec& p) {
  return p.type == ParamType::kPlugin       ? kind_name(p.plugin_kind)
         : p.type == ParamType::kPluginList ? "[[" + kind_name(p.plugin_kind) + "]]"
                                            : type_name(p.type);
}

// Every plugin as data: what `describe --json` prints and docs/plugins.md is generated from.
Json plugin_json(const PluginInfo& info) {
  Json parameters = Json::array();
  for (const ParameterSpec& p : info.parameters.specs()) {
    Json j{{"name", p.name}, {"type", type_shown(p)}, {"unit", p.unit}, {"doc", p.doc},
                     {"constraint", p.constraint_str()}, {"required", p.required()}};
    if (const Unit* u = find_unit(p.unit); u && p.type != ParamType::kPlugin && p.type != ParamType::kPluginList) {
      j["si_unit"] = u->si_name;
      j["si_factor"] = u->si ? Json(*u->si) : Json(nullptr);
      j["unit_meaning"] = u->meaning;
    }
    if (p.default_value) j["default"] = value_json(*p.default_value);
    else if (!p.default_plugin.empty()) j["default"] = p.default_plugin;
    else if (p.default_every_registered) j["default"] = p.default_str();
    else if (!p.default_plugins.empty()) j["default"] = p.default_plugins;
    else j["default"] = nullptr;
    if (p.type == ParamType::kChoice) j["choices"] = p.choices;
    if (p.type == ParamType::kPlugin || p.type == ParamType::kPluginList) j["plugin_kind"] = kind_name(p.plugin_kind);
    if (!p.follows.empty()) j["follows"] = {{"quantity", p.follows}, {"strict", p.follows_strictly}};
    if (!p.shares.empty()) j["shares"] = p.shares;
    parameters.push_back(std::move(j));
  }
  return {{"kind", kind_name(info.kind)}, {"name", info.name}, {"summary", info.summary}, {"doc", info.doc},
          {"source_file", info.source_file}, {"parameters", parameters}};
}

Json plugins_json(const Registry& registry) {
  Json all = Json::array();
  for (PluginKind k : kAllPluginKinds)
    for (const PluginInfo* info : registry.list(k)) all.push_back(plugin_json(*info));
  return Json{{"vibroheap", kVersion}, {"plugins", all}};
}

}  // namespace vibroheap
