#pragma once
// The application's registry: every plugin folder's registration function, in one place.
#include "vibroheap/core/registry.hpp"

namespace vibroheap {
void register_contact_laws(Registry& registry);
void register_excitations(Registry& registry);
void register_initial_profiles(Registry& registry);
void register_transport_laws(Registry& registry);
void register_analyses(Registry& registry);
void register_fitting_models(Registry& registry);
void register_studies(Registry& registry);

Registry make_registry();  // all of the above
}  // namespace vibroheap
