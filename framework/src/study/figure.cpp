#include "vibroheap/study/figure.hpp"

#include <cstdio>

#include "vibroheap/core/json.hpp"

namespace vibroheap {

std::string figures_to_json(const std::vector<Figure>& figures) {
  Json all = Json::array();
  for (const Figure& fig : figures) {
    Json panels = Json::array();
    for (const Panel& panel : fig.panels) {
      Json series = Json::array();
      for (const Series& se : panel.series)
        series.push_back({{"x", se.x}, {"y", se.y}, {"label", se.label}, {"row", se.row}, {"x_scale", se.x_scale},
                          {"y_scale", se.y_scale}, {"style", se.style}, {"color", se.color}, {"yerr", se.yerr}, {"z", se.z},
                          {"z_scale", se.z_scale}, {"z_label", se.z_label}});
      panels.push_back({{"title", panel.title}, {"xlabel", panel.xlabel}, {"ylabel", panel.ylabel}, {"logx", panel.logx},
                        {"logy", panel.logy}, {"series", series}});
    }
    all.push_back({{"name", fig.name}, {"title", fig.title}, {"share_x", fig.share_x}, {"panels", panels}});
  }
  return all.dump();
}

}  // namespace vibroheap
