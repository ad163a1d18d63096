// vibration_power — W'_vib (5.2), the power the vibrated base gives the grains, integrated over
// each period, and its ratio to M g v_vib against the thesis's 2/π (5.3).
#include <cmath>

#include "vibroheap/core/registry.hpp"
#include "vibroheap/dem/checkpoint.hpp"
#include "vibroheap/dem/measurement.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

class VibrationPower final : public Measurement {
 public:
  void start(const MeasurementSetup& setup, FrameStore& frames) override {
    setup_ = setup;
    frames_ = &frames;
    frames.define("power/time", {}, "s");
    frames.define("power/value", {}, "W");
    frames.define("power/ratio", {}, "1");
    frames.define("power/v_vib", {}, "m/s");
  }
  bool wants_steps() const override { return true; }

  void vibration_starts(const VibrationStart& start) override {
    previous_force_ = start.base.force;
    previous_position_ = start.base.position;
  }
  // (5.2): W = −∫ F_b dZ over the period, trapezoidal in the base position Z.
  void on_step(const BaseSample& b) override {
    work_ += -0.5 * (b.force + previous_force_) * (b.position - previous_position_);
    previous_force_ = b.force;
    previous_position_ = b.position;
  }
  void on_period(const PeriodSummary& s) override {
    const double power = setup_.source.period_means ? s.power : work_ / s.duration;
    frames_->append("power/time", s.seconds);
    frames_->append("power/value", power * setup_.units.power());
    frames_->append("power/ratio", s.v_vib > 0 && s.mass > 0 ? power / (s.mass * s.v_vib) : std::nan(""));
    frames_->append("power/v_vib", s.v_vib * setup_.units.velocity());
    work_ = 0;
  }
  void state(dem::NamedState& s) override {
    s.field("work", work_);
    s.field("previous_force", previous_force_);
    s.field("previous_position", previous_position_);
  }

  void finish(MeasurementOutput& o) override {
    if (!o.end.vibrated) return;
    if (!setup_.source.base_force()) {
      o.not_measured.insert({"vibration_power", "power_ratio", "vibration_velocity"});
      return;
    }
    const FrameStore& all = o.frames;
    const auto& t = all["power/time"].data;
    o.out.write_series("/observables/vibration_power", t, all["power/value"].data, "W");
    o.out.write_series("/observables/power_ratio", t, all["power/ratio"].data, "1");
    o.out.write_series("/observables/vibration_velocity", t, all["power/v_vib"].data, "m/s");
    o.out.write_series("/observables/power_ratio_two_over_pi", t, std::vector<double>(t.size(), 2 / M_PI), "1");
    const double mean = mean_after_ramp(t, all["power/ratio"].data);
    o.out.set_attribute("/observables/power_ratio", "mean_after_ramp", mean);
    o.out.set_attribute("/heap", "power_ratio_after_ramp", mean, "1");
    o.ctx.summarize("heap/power_ratio_after_ramp", mean, std::nan(""), "1", std::nan(""), "W'_vib/(M g v_vib) after the ramp (5.2)");
    char line[96];
    std::snprintf(line, sizeof line, "W'_vib/(M g v_vib) = %.3f after the ramp (2/π = 0.637)", mean);
    o.report.push_back(line);
    const Panel ratio{.xlabel = "t [s]", .ylabel = "W'_vib / (M g v_vib)",
                      .series = {{.x = "/observables/power_ratio/time", .y = "/observables/power_ratio/value", .label = "DEM"},
                                 {.x = "/observables/power_ratio_two_over_pi/time", .y = "/observables/power_ratio_two_over_pi/value",
                                  .label = "2/π (thesis 5.3)", .style = "dashed", .color = "red"}}};
    o.figure("dem_heap_power", "Vibration power (5.2) and energies", true).panels.push_back(ratio);
  }

 private:
  MeasurementSetup setup_;
  FrameStore* frames_ = nullptr;
  double work_ = 0, previous_force_ = 0, previous_position_ = 0;
};

}  // namespace

VIBROHEAP_PLUGIN(measurement, vibration_power) {
  registry.add<Measurement>(
      PluginInfo{.name = "vibration_power",
                 .summary = "W'_vib (5.2) over each period and W'_vib/(M g v_vib) against 2/π (5.3)",
                 .doc = "W'_vib = −(1/T) ∫ F_b dZ over each period (5.2), trapezoidal in the base position Z every step\n"
                        "(LAMMPS: its mean of −F_b Ż), and W'_vib/(M g v_vib), which the thesis finds near 2/π (5.3).\n"
                        "Writes /observables/{vibration_power, power_ratio, vibration_velocity, power_ratio_two_over_pi}\n"
                        "and the mean ratio after the ramp (/heap power_ratio_after_ramp, a summary number).",
                 .source_file = __FILE__,
                 .parameters = Schema{}},
      Factory<Measurement>([](const ParameterSet&, const PluginContext&) { return std::make_unique<VibrationPower>(); }));
}

}  // namespace vibroheap
