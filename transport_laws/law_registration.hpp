#pragma once
// Registers a transport-law struct as a plugin: the factory builds TransportOperator<Law> with the
// fields read from the study by their names in Law::kParameters (SI), so the face loop is compiled
// once per law with the law inlined, and a fit finds the same fields by the same names.
#include <array>
#include <memory>
#include <string>

#include "vibroheap/continuum/transport_law.hpp"
#include "vibroheap/core/registry.hpp"

namespace vibroheap {

template <class Law>
  requires HasParameterList<Law>
void add_transport_law(Registry& registry, PluginInfo info) {
  registry.add<TransportModel>(std::move(info), Factory<TransportModel>([](const ParameterSet& p, const PluginContext&) {
                                 std::array<double, Law::kParameters.size()> values;
                                 for (std::size_t k = 0; k < values.size(); ++k) values[k] = p.si(std::string(Law::kParameters[k]));
                                 const double margin = p.has("singular_margin") ? p.real("singular_margin") : 0.0;
                                 return std::make_unique<TransportOperator<Law>>(rebind_law<Law>(values.data()), margin);
                               }));
}

}  // namespace vibroheap
