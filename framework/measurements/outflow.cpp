// outflow — the grains on the plate and those that left over its edge, each period, and the
// fraction of the settled heap that left while vibrating.
#include <cmath>

#include "vibroheap/core/registry.hpp"
#include "vibroheap/dem/measurement.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

class Outflow final : public Measurement {
 public:
  void start(const MeasurementSetup&, FrameStore& frames) override {
    frames_ = &frames;
    frames.define("outflow/time", {}, "s");
    frames.define("outflow/grains", {}, "1");
    frames.define("outflow/left", {}, "1");
  }
  void on_period(const PeriodSummary& s) override {
    frames_->append("outflow/time", s.seconds);
    frames_->append("outflow/grains", s.free_grains);
    frames_->append("outflow/left", s.left);
  }
  void finish(MeasurementOutput& o) override {
    if (!o.end.vibrated) return;
    const auto& t = o.frames["outflow/time"].data;
    o.out.write_series("/observables/grains", t, o.frames["outflow/grains"].data, "1");
    o.out.write_series("/observables/outflow", t, o.frames["outflow/left"].data, "1");
    if (o.end.settled_grains > 0) {
      const double fraction = o.end.left / o.end.settled_grains;
      o.out.set_attribute("/heap", "outflow_fraction", fraction, "1");
      o.ctx.summarize("heap/outflow_fraction", fraction, std::nan(""), "1", std::nan(""),
                      "fraction of the settled grains that left over the edge while vibrating");
    }
    const Panel grains{.xlabel = "t [s]", .ylabel = "grains",
                       .series = {{.x = "/observables/grains/time", .y = "/observables/grains/value", .label = "on the plate"},
                                  {.x = "/observables/outflow/time", .y = "/observables/outflow/value", .label = "left over the edge"}}};
    o.figure("dem_heap_power", "Vibration power (5.2) and energies", true).panels.push_back(grains);
  }

 private:
  FrameStore* frames_ = nullptr;
};

}  // namespace

VIBROHEAP_PLUGIN(measurement, outflow) {
  registry.add<Measurement>(
      PluginInfo{.name = "outflow",
                 .summary = "grains on the plate and grains that left over its edge, each period",
                 .doc = "/observables/grains (free grains on the plate) and /observables/outflow (grains that left since\n"
                        "vibration began: their centre fell 3 d below the base), each period; the fraction of the settled\n"
                        "heap that left (/heap outflow_fraction, a summary number).",
                 .source_file = __FILE__,
                 .parameters = Schema{}},
      Factory<Measurement>([](const ParameterSet&, const PluginContext&) { return std::make_unique<Outflow>(); }));
}

}  // namespace vibroheap
