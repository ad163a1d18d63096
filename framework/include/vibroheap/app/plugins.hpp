#pragma once
// The application's registry: every plugin folder's registration (core/plugin_folders.hpp).
#include "vibroheap/core/json.hpp"
#include "vibroheap/core/plugin_folders.hpp"

namespace vibroheap {
Registry make_registry();  // every folder's plugins
// Every plugin as data (kind, name, summary, doc, source, each parameter's type, unit, SI factor,
// default, constraint, doc): what `describe --json` prints, docs/plugins.md is generated from and
// Python's vibroheap.plugins() returns.
std::string type_shown(const ParameterSpec& p);
Json plugin_json(const PluginInfo& info);
Json plugins_json(const Registry& registry);
}  // namespace vibroheap
