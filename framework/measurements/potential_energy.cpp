// potential_energy — U_g of the free grains (5.4) at the end of each period, its rate, and the
// inset of fig 5.4: the potential energy released against the vibration's W_vib^tot = M g v_vib.
#include <cmath>

#include "vibroheap/core/registry.hpp"
#include "vibroheap/dem/checkpoint.hpp"
#include "vibroheap/dem/measurement.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

class PotentialEnergy final : public Measurement {
 public:
  void start(const MeasurementSetup& setup, FrameStore& frames) override {
    setup_ = setup;
    frames_ = &frames;
    frames.define("potential/time", {}, "s");
    frames.define("potential/value", {}, "J");
    frames.define("potential/rate", {}, "W");
    frames.define("potential/rate_ratio", {}, "1");
  }
  void vibration_starts(const VibrationStart& start) override { previous_ = start.potential_energy; }
  void on_period(const PeriodSummary& s) override {
    const double rate = (s.potential_energy - previous_) / s.duration;
    frames_->append("potential/time", s.seconds);
    frames_->append("potential/value", s.potential_energy * setup_.units.energy());
    frames_->append("potential/rate", rate * setup_.units.power());
    frames_->append("potential/rate_ratio", s.v_vib > 0 && s.mass > 0 ? -rate / (s.mass * s.v_vib) : std::nan(""));
    previous_ = s.potential_energy;
  }
  void state(dem::NamedState& s) override { s.field("previous", previous_); }

  void finish(MeasurementOutput& o) override {
    if (!o.end.vibrated) return;
    const FrameStore& all = o.frames;
    const auto& t = all["potential/time"].data;
    o.out.write_series("/observables/potential_energy", t, all["potential/value"].data, "J");
    // Rates need summaries one period apart: imported dump frames are not.
    if (!setup_.source.periodic) {
      o.not_measured.insert({"potential_rate", "potential_rate_ratio"});
      return;
    }
    o.out.write_series("/observables/potential_rate", t, all["potential/rate"].data, "W");
    o.out.write_series("/observables/potential_rate_ratio", t, all["potential/rate_ratio"].data, "1");
    const double mean = mean_after_ramp(t, all["potential/rate_ratio"].data);
    o.out.set_attribute("/heap", "potential_rate_ratio_after_ramp", mean, "1");
    o.ctx.summarize("heap/potential_rate_ratio_after_ramp", mean, std::nan(""), "1", std::nan(""),
                    "−U̇_g/(M g v_vib) after the ramp: the potential energy released against the vibration's power (fig 5.4 inset)");
    const Panel released{.xlabel = "t [s]", .ylabel = "−(dU_g/dt) / (M g v_vib)",  // matplotlib drops the combining dot of U̇
                         .series = {{.x = "/observables/potential_rate_ratio/time", .y = "/observables/potential_rate_ratio/value",
                                     .label = "potential energy released (fig 5.4 inset)"}}};
    o.figure("dem_heap_power", "Vibration power (5.2) and energies", true).panels.push_back(released);
  }

 private:
  MeasurementSetup setup_;
  FrameStore* frames_ = nullptr;
  double previous_ = 0;  // U_g at the end of the previous period [m g d]
};

}  // namespace

VIBROHEAP_PLUGIN(measurement, potential_energy) {
  registry.add<Measurement>(
      PluginInfo{.name = "potential_energy",
                 .summary = "U_g (5.4) each period, its rate, and −U̇_g/(M g v_vib) (fig 5.4 inset)",
                 .doc = "U_g = Σ m g z of the free grains at the end of each period (5.4) [J], its rate over the period [W],\n"
                        "and −U̇_g/(M g v_vib): the potential energy the relaxing heap releases against W_vib^tot = M g v_vib\n"
                        "(5.1), the inset of thesis fig 5.4, with its mean after the ramp as a summary number. Imported\n"
                        "dumps give U_g only (their frames are not one period apart).",
                 .source_file = __FILE__,
                 .parameters = Schema{}},
      Factory<Measurement>([](const ParameterSet&, const PluginContext&) { return std::make_unique<PotentialEnergy>(); }));
}

}  // namespace vibroheap
