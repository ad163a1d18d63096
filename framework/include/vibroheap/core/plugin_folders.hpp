#pragma once
// Each plugin folder's registration function, defined in its register.cpp as one line per plugin:
//
//   void register_transport_laws(Registry& registry) {
//     VIBROHEAP_REGISTER(transport_law, ndt);
//     ...
//   }
//
// A new plugin is its own file(s) plus that one line; CMake compiles every .cpp of the folder.
#include "vibroheap/core/registry.hpp"

namespace vibroheap {
void register_contact_laws(Registry& registry);
void register_excitations(Registry& registry);
void register_initial_profiles(Registry& registry);
void register_initial_terrains(Registry& registry);
void register_transport_laws(Registry& registry);
void register_analyses(Registry& registry);
void register_fitting_models(Registry& registry);
void register_measurements(Registry& registry);
void register_studies(Registry& registry);
}  // namespace vibroheap

// Calls the registration function VIBROHEAP_PLUGIN(kind, name) defines in the plugin's own file.
#define VIBROHEAP_REGISTER(kind, name)                                   \
  do {                                                                   \
    void register_##kind##_##name(::vibroheap::Registry& registry);      \
    register_##kind##_##name(registry);                                  \
  } while (false)
