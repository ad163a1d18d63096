#pragma once
// JSON in vibroheap is written with nlohmann-json (provenance, figures, plugin docs, sweeps), never
// by hand. Non-finite numbers are not JSON: they are written as the strings "inf", "-inf", "nan".
#include <nlohmann/json.hpp>

#include "vibroheap/core/parameters.hpp"

namespace vibroheap {

using Json = nlohmann::ordered_json;  // keys in the order written: "type" first, as a user reads it

Json value_json(const Value& v);
Json parameters_json(const ParameterSet& p);  // {"type": ..., key: value, ..., nested plugins}

}  // namespace vibroheap
