// surface_profile — h(r, t) (4.12) of the vibrated heap every profile_interval: the top of the
// highest grain above the base's top in bins of 1 d, smoothed over 5 d. /profiles/h feeds the
// study's [analysis] (flux, slope, v̄) and its fits.
#include <cmath>

#include "vibroheap/core/registry.hpp"
#include "vibroheap/dem/heap.hpp"
#include "vibroheap/dem/measurement.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

class SurfaceProfile final : public Measurement {
 public:
  void start(const MeasurementSetup& setup, FrameStore& frames) override {
    setup_ = setup;
    frames_ = &frames;
    frames.define("profile/time", {}, "s");
    frames.define("profile/value", {bins()}, "m");
  }
  void on_profile_frame(const GrainFrame<2>& f) override { record(f); }
  void on_profile_frame(const GrainFrame<3>& f) override { record(f); }

  void finish(MeasurementOutput& o) override {
    if (!o.end.vibrated) return;
    const FrameStore& all = o.frames;
    ProfileSequence seq;
    seq.geometry = setup_.dimension == 2 ? Geometry::kPlanar : Geometry::kAxisymmetric;
    const std::size_t n = bins();
    for (std::size_t k = 0; k < n; ++k) seq.r.push_back((static_cast<double>(k) + 0.5) * setup_.units.length);
    for (std::size_t f = 0; f < all["profile/time"].rows; ++f)
      seq.add_frame(all["profile/time"].data[f], std::span<const double>(all["profile/value"].data.data() + f * n, n));
    Panel p{.title = "", .xlabel = "r [mm]", .ylabel = "h [mm]"};
    const std::size_t frames = seq.frames();
    for (std::size_t f = 0; f < frames; f += std::max<std::size_t>(1, frames / 6))
      p.series.push_back({.x = "/profiles/h/r", .y = "/profiles/h/value", .label = "t = " + std::to_string(seq.times[f]).substr(0, 5) + " s",
                          .row = static_cast<int>(f), .x_scale = 1e3, .y_scale = 1e3});
    o.figure("dem_heap_profiles", "Surface profiles h(r, t) (4.12)").panels.push_back(p);
    o.ctx.publish_profiles("h", std::move(seq));
  }

 private:
  std::size_t bins() const { return static_cast<std::size_t>(std::ceil(setup_.radius)); }
  template <int D>
  void record(const GrainFrame<D>& f) {
    std::vector<double> h = dem::surface_profile(f.grains, setup_.radius, f.base_top);
    for (double& x : h) x *= setup_.units.length;
    frames_->append("profile/time", f.seconds);
    frames_->append("profile/value", h);
  }
  MeasurementSetup setup_;
  FrameStore* frames_ = nullptr;
};

}  // namespace

VIBROHEAP_PLUGIN(measurement, surface_profile) {
  registry.add<Measurement>(
      PluginInfo{.name = "surface_profile",
                 .summary = "h(r, t) (4.12) every profile_interval: /profiles/h for the analysis and the fits",
                 .doc = "In bins of 1 d of r (2D: r = |x|, both flanks averaged; 3D: annuli) the top of the highest grain\n"
                        "above the base's top, then a 5 d moving average (thesis (4.12)), every profile_interval of the\n"
                        "study (the lab profiler's 50 Hz: 0.02 s) and at the start of vibration. Writes /profiles/h\n"
                        "{time, r, value} [m] and hands it to the study's [analysis].",
                 .source_file = __FILE__,
                 .parameters = Schema{}},
      Factory<Measurement>([](const ParameterSet&, const PluginContext&) { return std::make_unique<SurfaceProfile>(); }));
}

}  // namespace vibroheap
