// kinetic_energy — the free grains' translational kinetic energy at the end of each period.
#include "vibroheap/core/registry.hpp"
#include "vibroheap/dem/measurement.hpp"
#include "vibroheap/io/output_file.hpp"

namespace vibroheap {
namespace {

class KineticEnergy final : public Measurement {
 public:
  void start(const MeasurementSetup& setup, FrameStore& frames) override {
    setup_ = setup;
    frames_ = &frames;
    frames.define("kinetic/time", {}, "s");
    frames.define("kinetic/value", {}, "J");
  }
  void on_period(const PeriodSummary& s) override {
    frames_->append("kinetic/time", s.seconds);
    frames_->append("kinetic/value", s.kinetic_energy * setup_.units.energy());
  }
  void finish(MeasurementOutput& o) override {
    if (!o.end.vibrated) return;
    if (!setup_.source.velocities) {
      o.not_measured.insert("kinetic_energy");
      return;
    }
    o.out.write_series("/observables/kinetic_energy", o.frames["kinetic/time"].data, o.frames["kinetic/value"].data, "J");
  }

 private:
  MeasurementSetup setup_;
  FrameStore* frames_ = nullptr;
};

}  // namespace

VIBROHEAP_PLUGIN(measurement, kinetic_energy) {
  registry.add<Measurement>(
      PluginInfo{.name = "kinetic_energy",
                 .summary = "kinetic energy of the free grains at the end of each period",
                 .doc = "E_k = Σ ½ m v² of the free grains at the end of each period [J], /observables/kinetic_energy.\n"
                        "Not measured from dumps that hold no velocities.",
                 .source_file = __FILE__,
                 .parameters = Schema{}},
      Factory<Measurement>([](const ParameterSet&, const PluginContext&) { return std::make_unique<KineticEnergy>(); }));
}

}  // namespace vibroheap
