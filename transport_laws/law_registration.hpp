#pragma once
// Registers a transport-law struct as a plugin: the factory builds TransportOperator<Law>, so the
// face loop is compiled once per law with the law inlined.
#include <memory>

#include "vibroheap/continuum/transport_law.hpp"
#include "vibroheap/core/registry.hpp"

namespace vibroheap {

template <class Law, class MakeLaw>
void add_transport_law(Registry& registry, PluginInfo info, MakeLaw make_law) {
  registry.add<TransportModel>(std::move(info), Factory<TransportModel>([make_law](const ParameterSet& p, const PluginContext&) {
                                 const double margin = p.has("singular_margin") ? p.real("singular_margin") : 0.0;
                                 return std::make_unique<TransportOperator<Law>>(make_law(p), margin);
                               }));
}

}  // namespace vibroheap
