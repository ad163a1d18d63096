// fit_lab_data — imports a laser profiler's profile CSV (docs/profile-csv.md) and publishes it, so
// that the study file's [analysis] and [[fits]] tables turn it into c and c₀ (thesis §3.3).
#include <cstdio>

#include "vibroheap/core/registry.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

class FitLabData final : public Study {
 public:
  explicit FitLabData(ProfileSequence seq, std::string source) : seq_(std::move(seq)), source_(std::move(source)) {}
  void run(RunContext& ctx) override {
    std::printf("imported %s: %zu profiles × %zu samples, t = %g … %g s, r = %g … %g mm (%s)\n", source_.c_str(), seq_.frames(),
                seq_.r.size(), seq_.times.front(), seq_.times.back(), seq_.r.front() * 1e3, seq_.r.back() * 1e3,
                geometry_name(seq_.geometry).c_str());
    ctx.out.set_attribute("/profiles", "source", source_);
    ctx.publish_profiles("h", std::move(seq_));
  }

 private:
  ProfileSequence seq_;
  std::string source_;
};

}  // namespace

VIBROHEAP_PLUGIN(study, fit_lab_data) {
  Schema s = study_schema();
  s.text("file", "the profile CSV (relative to the study file)");
  s.plugin("excitation", PluginKind::kExcitation,
           "the plate motion of the experiment that recorded the file; the fits' v_vib follows it (unset: typed in each fit)")
      .unset_by_default();
  registry.add<Study>(
      PluginInfo{.name = "fit_lab_data",
                 .summary = "import a lab profile CSV; its [analysis] and [[fits]] give c and c₀ with uncertainties",
                 .doc = "Reads the CSV (docs/profile-csv.md; every malformed line is an error with its line number) and\n"
                        "publishes it as /profiles/h for the study's [analysis] (flux, slope, v̄, v_t0) and [[fits]] (ndt, ndt_surface).",
                 .source_file = __FILE__,
                 .parameters = std::move(s)},
      Factory<Study>([](const ParameterSet& p, const PluginContext&) {
        const std::string path = study_relative_path(p, "file");
        return std::make_unique<FitLabData>(read_profiles_csv(path), path);
      }));
}

}  // namespace vibroheap
