#pragma once
// Analyses (plugins of kind `analysis`): turn a published profile sequence into /analysis/<label>
// datasets and figures. A study publishes its profile sequences (RunContext::publish_profiles);
// an `[analysis]` table in any study file, or `vibroheap analyze FILE`, runs the same code on them.
#include <string>
#include <vector>

#include "vibroheap/analysis/data_table.hpp"
#include "vibroheap/analysis/profile_sequence.hpp"
#include "vibroheap/core/parameters.hpp"
#include "vibroheap/study/figure.hpp"

namespace vibroheap {

class OutputFile;

class Analysis {
 public:
  static constexpr PluginKind kKind = PluginKind::kAnalysis;
  virtual ~Analysis() = default;
  // Writes /analysis/<label> and its figures; returns the same numbers as a table for the fits.
  virtual DataTable analyze(const ProfileSequence& seq, const std::string& label, OutputFile& out,
                            std::vector<Figure>& figures) const = 0;
};

}  // namespace vibroheap
