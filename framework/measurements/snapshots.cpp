// snapshots — H5MD particle snapshots of the free grains every snapshot_interval (and the settled
// heap of a settle-only run), with an XDMF file so ParaView opens them. A snapshot run file is
// what a later study's initial_state reads.
#include <cmath>

#include "vibroheap/core/registry.hpp"
#include "vibroheap/dem/checkpoint.hpp"
#include "vibroheap/dem/measurement.hpp"
#include "vibroheap/dem/xdmf.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

class Snapshots final : public Measurement {
 public:
  void start(const MeasurementSetup& setup, FrameStore& frames) override {
    setup_ = setup;
    frames_ = &frames;
    frames.define("snapshot/time", {}, "s");
    frames.define("snapshot/step", {}, "1");
    frames.define("snapshot/count", {}, "1");
    // The rows' width, the most grains of any frame, is known once vibration begins.
  }
  void vibration_starts(const VibrationStart& start) override { define_grain_channels(start.most_grains); }
  void on_snapshot(const GrainFrame<2>& f) override { record(f); }
  void on_snapshot(const GrainFrame<3>& f) override { record(f); }
  void state(dem::NamedState& s) override {
    std::size_t most = max_grains_;
    s.field("max_grains", most);
    if (s.restoring() && most > 0) define_grain_channels(most);
  }

  void finish(MeasurementOutput& o) override {
    // Rows beyond each frame's count are NaN, ids −1.
    const FrameStore& all = o.frames;
    const std::size_t D = static_cast<std::size_t>(setup_.dimension), n = max_grains_;
    const auto& t = all["snapshot/time"].data;
    if (!channels_) return;
    o.out.write_series("/particles/grains/position", t, all["snapshot/position"].data, "m", {n, D});
    o.out.write_series("/particles/grains/velocity", t, all["snapshot/velocity"].data, "m/s", {n, D});
    if (D == 2) o.out.write_series("/particles/grains/omega", t, all["snapshot/omega2"].data, "1/s", {n});
    else o.out.write_series("/particles/grains/omega", t, all["snapshot/omega3"].data, "1/s", {n, 3});
    o.out.write_series("/particles/grains/radius", t, all["snapshot/radius"].data, "m", {n});
    o.out.write_series("/particles/grains/id", t, all["snapshot/id"].data, "1", {n});
    o.out.write_series("/particles/grains/count", t, all["snapshot/count"].data, "1");
    o.out.set_attribute("/particles/grains", "dimension", static_cast<std::int64_t>(D));
    // XDMF next to the run file, for ParaView.
    dem::SnapshotLayout layout{setup_.dimension, n, t, {}, o.out.final_path().filename().string()};
    for (double c : all["snapshot/count"].data) layout.counts.push_back(static_cast<std::size_t>(c));
    o.ctx.companion_files.emplace_back("run.xdmf", dem::xdmf_text(layout));
  }

 private:
  void define_grain_channels(std::size_t most) {
    if (channels_) return;
    max_grains_ = most;
    const std::size_t D = static_cast<std::size_t>(setup_.dimension);
    frames_->define("snapshot/position", {most, D}, "m");
    frames_->define("snapshot/velocity", {most, D}, "m/s");
    frames_->define(D == 2 ? "snapshot/omega2" : "snapshot/omega3", D == 2 ? std::vector<std::size_t>{most} : std::vector<std::size_t>{most, 3},
                    "1/s");
    frames_->define("snapshot/radius", {most}, "m");
    frames_->define("snapshot/id", {most}, "1");
    channels_ = true;
  }
  template <int D>
  void record(const GrainFrame<D>& f) {
    const dem::Grains<D>& g = f.grains;
    const std::size_t n = g.free_count(), nb = g.prescribed, spin = D == 2 ? 1 : 3;
    define_grain_channels(n);  // a settle-only run's one snapshot: its own count
    if (n > max_grains_)  // grains only leave; an imported frame with more is not of this run
      throw Error(ErrorCategory::kIo, "a snapshot at t = " + exact_number_str(f.seconds) + " s holds " + std::to_string(n) +
                                          " grains, more than the " + std::to_string(max_grains_) + " the run started vibrating with");
    const std::size_t m = max_grains_;
    std::vector<double> x(m * D, std::nan("")), v(m * D, std::nan("")), w(m * spin, std::nan("")), r(m, std::nan("")), id(m, -1);
    const double L = setup_.units.length, V = setup_.units.velocity(), W = 1 / setup_.units.time();
    for (std::size_t k = 0; k < n; ++k) {
      for (int a = 0; a < D; ++a) {
        x[k * D + a] = g.position[nb + k][a] * L;
        v[k * D + a] = g.velocity[nb + k][a] * V;
      }
      if constexpr (D == 2) {
        w[k] = g.omega[nb + k] * W;
      } else {
        for (int a = 0; a < 3; ++a) w[k * 3 + a] = g.omega[nb + k][a] * W;
      }
      r[k] = g.radius[nb + k] * L;
      id[k] = static_cast<double>(g.id[nb + k]);
    }
    frames_->append("snapshot/time", f.seconds);
    frames_->append("snapshot/step", static_cast<double>(f.step));
    frames_->append("snapshot/count", static_cast<double>(n));
    frames_->append("snapshot/position", x);
    frames_->append("snapshot/velocity", v);
    frames_->append(D == 2 ? "snapshot/omega2" : "snapshot/omega3", w);
    frames_->append("snapshot/radius", r);
    frames_->append("snapshot/id", id);
  }

  MeasurementSetup setup_;
  FrameStore* frames_ = nullptr;
  std::size_t max_grains_ = 0;
  bool channels_ = false;
};

}  // namespace

VIBROHEAP_PLUGIN(measurement, snapshots) {
  registry.add<Measurement>(
      PluginInfo{.name = "snapshots",
                 .summary = "H5MD particle snapshots every snapshot_interval, with run.xdmf for ParaView",
                 .doc = "Positions, velocities, angular velocities, radii and ids of the free grains every\n"
                        "snapshot_interval and at the start of vibration (a settle-only run: the settled heap), as\n"
                        "H5MD /particles/grains/<field>/{step, time, value}; rows beyond a frame's count are NaN (ids −1).\n"
                        "run.xdmf next to the run file opens them in ParaView. A run file with snapshots can be a later\n"
                        "study's initial_state.",
                 .source_file = __FILE__,
                 .parameters = Schema{}},
      Factory<Measurement>([](const ParameterSet&, const PluginContext&) { return std::make_unique<Snapshots>(); }));
}

}  // namespace vibroheap
