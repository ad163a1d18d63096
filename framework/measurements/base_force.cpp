// base_force — the free grains' vertical force on the base: its mean over each period, samples at
// `samples_per_period` a period, and the thesis's fig 6.5, F_b/(M g) over the last four periods.
#include <cmath>

#include "vibroheap/core/registry.hpp"
#include "vibroheap/dem/checkpoint.hpp"
#include "vibroheap/dem/measurement.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

class BaseForce final : public Measurement {
 public:
  explicit BaseForce(int samples_per_period) : samples_per_period_(samples_per_period) {}

  void start(const MeasurementSetup& setup, FrameStore& frames) override {
    setup_ = setup;
    frames_ = &frames;
    frames.define("base_force/period_time", {}, "s");
    frames.define("base_force/period_mean", {}, "N");
    frames.define("base_force/time", {}, "s");
    frames.define("base_force/value", {}, "N");
  }
  bool wants_steps() const override { return true; }
  int base_samples_per_period() const override { return samples_per_period_; }

  void vibration_starts(const VibrationStart& start) override { steps_per_period_ = start.steps_per_period; }
  void on_step(const BaseSample& b) override { force_sum_ += b.force; }
  void on_base_sample(const BaseSample& b) override {
    frames_->append("base_force/time", b.seconds);
    frames_->append("base_force/value", b.force * setup_.units.force());
  }
  void on_period(const PeriodSummary& s) override {
    // The engine's own mean (LAMMPS's period table), else the sum of this period's steps.
    const double mean = setup_.source.period_means ? s.base_force : force_sum_ / static_cast<double>(steps_per_period_);
    frames_->append("base_force/period_time", s.seconds);
    frames_->append("base_force/period_mean", mean * setup_.units.force());
    force_sum_ = 0;
  }
  void state(dem::NamedState& s) override {
    s.field("force_sum", force_sum_);
    s.field("steps_per_period", steps_per_period_);
  }

  void finish(MeasurementOutput& o) override {
    if (!o.end.vibrated) return;
    if (!setup_.source.base_force()) {
      o.not_measured.insert("base_force");
      return;
    }
    const FrameStore& all = o.frames;
    o.out.write_series("/observables/base_force", all["base_force/period_time"].data, all["base_force/period_mean"].data, "N");
    const auto& ft = all["base_force/time"].data;
    const auto& fv = all["base_force/value"].data;
    o.out.write_series("/observables/base_force_samples", ft, fv, "N");
    // Fig 6.5: F_b/(M g) over the last four periods, M the free grains' mass at the end.
    if (!(o.end.weight > 0) || ft.empty()) return;
    const double T = setup_.period * setup_.units.time(), from = ft.back() - 4 * T;
    std::vector<double> phase, over_weight;
    for (std::size_t k = 0; k < ft.size(); ++k)
      if (ft[k] > from) {
        phase.push_back((ft[k] - from) / T);
        over_weight.push_back(-fv[k] / o.end.weight);
      }
    o.out.write("/observables/base_force_periods/t_over_T", std::span<const double>(phase), "1");
    o.out.write("/observables/base_force_periods/over_weight", std::span<const double>(over_weight), "1");
    o.out.set_attribute("/observables/base_force_periods", "start", from, "s");
    o.figure("dem_heap_base_force", "Force on the base grains over the last four periods (thesis fig 6.5)")
        .panels.push_back(Panel{.xlabel = "t / T", .ylabel = "F_b / (M g)",
                                .series = {{.x = "/observables/base_force_periods/t_over_T",
                                            .y = "/observables/base_force_periods/over_weight", .label = "DEM"}}});
  }

 private:
  int samples_per_period_;
  MeasurementSetup setup_;
  FrameStore* frames_ = nullptr;
  double force_sum_ = 0;
  std::int64_t steps_per_period_ = 1;
};

}  // namespace

VIBROHEAP_PLUGIN(measurement, base_force) {
  Schema s;
  s.integer("samples_per_period", "1", "samples of the force a period (fig 6.5)").defaults(std::int64_t{32}).at_least(1);
  registry.add<Measurement>(
      PluginInfo{.name = "base_force",
                 .summary = "force of the grains on the base: per-period mean, samples, F_b/(M g) over four periods (fig 6.5)",
                 .doc = "F_b, the vertical force the free grains exert on the base grains [N] (negative: pressing down).\n"
                        "/observables/base_force: its mean over each period; /observables/base_force_samples:\n"
                        "samples_per_period values a period; /observables/base_force_periods: −F_b/(M g) against t/T over\n"
                        "the last four periods, M the free grains' mass at the end (thesis fig 6.5). Needs an engine with\n"
                        "the base force (vibroheap's steps or LAMMPS's period tables; not imported dumps).",
                 .source_file = __FILE__,
                 .parameters = std::move(s)},
      Factory<Measurement>([](const ParameterSet& p, const PluginContext&) {
        return std::make_unique<BaseForce>(static_cast<int>(p.integer("samples_per_period")));
      }));
}

}  // namespace vibroheap
