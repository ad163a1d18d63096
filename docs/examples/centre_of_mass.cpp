// centre_of_mass — the worked example of docs/dem.md, "Writing a measurement": the height of the
// free grains' centre of mass, z_cm = Σ m z / Σ m, at every profile frame. As the heap relaxes its
// centre of mass sinks; M g z_cm is its potential energy U_g (5.4), which the test of this example
// (tests/physics/dem_measurement_test.cpp) checks against the potential_energy measurement.
//
// A measurement is this one file in framework/measurements/ plus one line in that folder's
// register.cpp:   VIBROHEAP_REGISTER(measurement, centre_of_mass);
#include "vibroheap/core/registry.hpp"
#include "vibroheap/dem/measurement.hpp"
#include "vibroheap/io/output_file.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

class CentreOfMass final : public Measurement {
 public:
  // 1. Channels: rows with units in the run's frame store (checkpoints carry them to segments).
  void start(const MeasurementSetup& setup, FrameStore& frames) override {
    units_ = setup.units;
    frames_ = &frames;
    frames.define("centre_of_mass/time", {}, "s");
    frames.define("centre_of_mass/height", {}, "m");
    frames.define("centre_of_mass/mass", {}, "kg");
  }
  // 2. Events: here the profile frames, every profile_interval, from any engine.
  void on_profile_frame(const GrainFrame<2>& f) override { record(f); }
  void on_profile_frame(const GrainFrame<3>& f) override { record(f); }
  // 3. Output: datasets, a summary number and a figure, from the rows of the whole run.
  void finish(MeasurementOutput& o) override {
    if (!o.end.vibrated) return;
    const auto& t = o.frames["centre_of_mass/time"].data;
    const auto& z = o.frames["centre_of_mass/height"].data;
    o.out.write_series("/observables/centre_of_mass_height", t, z, "m");
    o.out.write_series("/observables/centre_of_mass_mass", t, o.frames["centre_of_mass/mass"].data, "kg");
    if (!z.empty())
      o.ctx.summarize("heap/centre_of_mass_drop", (z.front() - z.back()) * 1e3, std::nan(""), "mm", std::nan(""),
                      "how far the free grains' centre of mass sank while vibrating");
    o.figure("dem_heap_centre_of_mass", "Centre of mass of the free grains")
        .panels.push_back(Panel{.xlabel = "t [s]", .ylabel = "z_cm [mm]",
                                .series = {{.x = "/observables/centre_of_mass_height/time",
                                            .y = "/observables/centre_of_mass_height/value", .label = "DEM", .y_scale = 1e3}}});
  }
  // (A measurement that accumulates between events also lists its accumulators in state(); this
  // one keeps nothing between frames.)

 private:
  template <int D>
  void record(const GrainFrame<D>& f) {
    double mass = 0, moment = 0;
    for (std::size_t k = f.grains.prescribed; k < f.grains.size(); ++k) {
      mass += f.grains.mass(k);
      moment += f.grains.mass(k) * f.grains.position[k][D - 1];
    }
    frames_->append("centre_of_mass/time", f.seconds);
    frames_->append("centre_of_mass/height", mass > 0 ? moment / mass * units_.length : std::nan(""));
    frames_->append("centre_of_mass/mass", mass * units_.mass);
  }
  dem::DemUnits units_;
  FrameStore* frames_ = nullptr;
};

}  // namespace

VIBROHEAP_PLUGIN(measurement, centre_of_mass) {
  registry.add<Measurement>(
      PluginInfo{.name = "centre_of_mass",
                 .summary = "height of the free grains' centre of mass at every profile frame",
                 .doc = "z_cm = Σ m z / Σ m over the free grains (above the base's rest position) [m] and their mass [kg],\n"
                        "every profile_interval: /observables/centre_of_mass_height and _mass. M g z_cm = U_g (5.4).",
                 .source_file = __FILE__,
                 .parameters = Schema{}},
      Factory<Measurement>([](const ParameterSet&, const PluginContext&) { return std::make_unique<CentreOfMass>(); }));
}

}  // namespace vibroheap
