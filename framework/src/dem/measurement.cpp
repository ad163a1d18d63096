#include "vibroheap/dem/measurement.hpp"

#include <algorithm>

#include "vibroheap/study/study.hpp"

namespace vibroheap {

Figure& MeasurementOutput::figure(const std::string& name, const std::string& title, bool share_x) {
  auto found = std::find_if(ctx.figures.begin(), ctx.figures.end(), [&](const Figure& f) { return f.name == name; });
  if (found != ctx.figures.end()) return *found;
  ctx.figures.push_back(Figure{.name = name, .title = title, .share_x = share_x});
  return ctx.figures.back();
}

double mean_after_ramp(const std::vector<double>& t, const std::vector<double>& v) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < v.size() && k < t.size(); ++k)
    if (t[k] > 0 && std::isfinite(v[k])) {
      sum += v[k];
      ++n;
    }
  return n ? sum / double(n) : std::nan("");
}

}  // namespace vibroheap
