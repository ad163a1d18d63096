#pragma once
// The application's registry: every plugin folder's registration (core/plugin_folders.hpp).
#include "vibroheap/core/plugin_folders.hpp"

namespace vibroheap {
Registry make_registry();  // every folder's plugins
}  // namespace vibroheap
