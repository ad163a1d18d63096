#pragma once
// Figures as data. A study describes its figures (panels of series read from datasets of its own
// run file); the one shared plotting script, scripts/plot_figures.py, draws every study's figures
// from that description. No study carries plotting code of its own.

#include <string>
#include <vector>

namespace vibroheap {

struct Series {
  std::string x = {};          // dataset path, e.g. "/observables/gamma/time"
  std::string y = {};          // dataset path; a 2-D dataset needs `row`
  std::string label = {};
  int row = -1;             // row of 2-D datasets (one time of /profiles/h/value; one position of /analysis)
  double x_scale = 1.0;     // plotted x = x_scale * data (unit conversion for the axis label)
  double y_scale = 1.0;
  std::string style = "line";  // line | points | dashed | errorbar (y ± yerr) | band (shaded y ± yerr)
                               // | hillshade (z over x, y: shaded relief with contours) | map (z over x, y: colours, a bar)
  std::string color = {};        // matplotlib colour; "" = cycle
  std::string yerr = {};         // dataset path of the 1σ for errorbar and band
  std::string z = {};            // hillshade, map: a field [ny, nx] (or [frame, ny, nx] with `row`) over x [nx], y [ny]
  double z_scale = 1.0;
  std::string z_label = {};      // the colour bar's label
};

struct Panel {
  std::string title = {}, xlabel = {}, ylabel = {};
  std::vector<Series> series = {};
  bool logx = false, logy = false;
};

struct Figure {
  std::string name = {}; // file stem: figures/<name>.png
  std::string title = {};
  std::vector<Panel> panels = {};  // stacked vertically, shared x when `share_x`
  bool share_x = false;
};

std::string figures_to_json(const std::vector<Figure>& figures);

}  // namespace vibroheap
