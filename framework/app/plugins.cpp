#include "vibroheap/app/plugins.hpp"

namespace vibroheap {

Registry make_registry() {
  Registry registry;
  register_contact_laws(registry);
  register_excitations(registry);
  register_initial_profiles(registry);
  register_transport_laws(registry);
  register_analyses(registry);
  register_fitting_models(registry);
  register_measurements(registry);
  register_studies(registry);
  return registry;
}

}  // namespace vibroheap
