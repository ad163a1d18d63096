#include "vibroheap/study/figure.hpp"

#include <cstdio>

#include "vibroheap/core/parameters.hpp"

namespace vibroheap {

namespace {
std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}
}  // namespace

std::string figures_to_json(const std::vector<Figure>& figures) {
  std::string s = "[";
  for (std::size_t f = 0; f < figures.size(); ++f) {
    const Figure& fig = figures[f];
    s += (f ? ", " : "") + std::string("{\"name\": ") + json_quote(fig.name) + ", \"title\": " + json_quote(fig.title) +
         ", \"share_x\": " + (fig.share_x ? "true" : "false") + ", \"panels\": [";
    for (std::size_t p = 0; p < fig.panels.size(); ++p) {
      const Panel& panel = fig.panels[p];
      s += (p ? ", " : "") + std::string("{\"title\": ") + json_quote(panel.title) + ", \"xlabel\": " +
           json_quote(panel.xlabel) + ", \"ylabel\": " + json_quote(panel.ylabel) +
           ", \"logx\": " + (panel.logx ? "true" : "false") + ", \"logy\": " + (panel.logy ? "true" : "false") +
           ", \"series\": [";
      for (std::size_t i = 0; i < panel.series.size(); ++i) {
        const Series& se = panel.series[i];
        s += (i ? ", " : "") + std::string("{\"x\": ") + json_quote(se.x) + ", \"y\": " + json_quote(se.y) +
             ", \"label\": " + json_quote(se.label) + ", \"row\": " + std::to_string(se.row) +
             ", \"x_scale\": " + num(se.x_scale) + ", \"y_scale\": " + num(se.y_scale) +
             ", \"style\": " + json_quote(se.style) + ", \"color\": " + json_quote(se.color) + ", \"yerr\": " + json_quote(se.yerr) + "}";
      }
      s += "]}";
    }
    s += "]}";
  }
  return s + "]";
}

}  // namespace vibroheap
