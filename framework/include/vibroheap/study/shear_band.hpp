#pragma once
// The shear-band stage (thesis §5.3, §6.1): from the DEM's depth profiles and the profile
// analysis of the same run to the h-proportional shear band and the NDT law it implies.
//
//   1. For each analysis position and time bin of the profile analysis, v_t(z′) averaged over the
//      bin's frames is fitted by v_t = v_t0 exp(−z′/h_s) (5.5) on the upper half of the layer,
//      z′ <= h/2, where h > 5d (the thesis's rules, §5.3.1); a thinner layer, or fewer than three
//      points in its upper half, gives no estimate (counted, never a value).
//   2. h_s/h against |∇h| fitted by h_s/h = a|∇h| (5.6)                       → a   (thesis 2.2)
//   3. v_t0 against |∇h| fitted by (3.10) with μ fixed                         → c₀  (thesis 0.12)
//   4. v̄ against |∇h| fitted by the NDT law (3.8) with the same μ fixed       → c   (thesis 0.053)
//   5. v̄ against |∇h| fitted by χ-NDT (6.1)–(6.2) with a fixed to step 2's   → c₀ of (6.1)
//   6. (3.12): c₀/c against the thesis's ≈ 2 and against 1/χ(μ) of (6.4) with the measured a.
//
// Time averaging: the thesis fits instantaneous 50 Hz profiles; a DEM frame here already averages
// 32 samples over 0.02 s, and averaging the frames of each analysis bin puts (v_t0, h_s) on the
// same time base as (|∇h|, h, v̄), so that every point of figs 5.8–5.10 is one point of fig 5.2.
// Bins with |∇h| >= μ are left out of steps 3–5 (the laws diverge there) and counted.
#include <string>
#include <vector>

#include "vibroheap/analysis/data_table.hpp"
#include "vibroheap/analysis/depth_profiles.hpp"
#include "vibroheap/config/study_file.hpp"
#include "vibroheap/study/figure.hpp"

namespace vibroheap {

class OutputFile;
class Registry;
struct SummaryEntry;

// One (5.5) fit, in SI; `no_estimate` says why there is none (then the numbers are NaN).
struct ExponentialProfileEstimate {
  double surface_velocity = 0, surface_velocity_sigma = 0;  // v_t0 [m/s]
  double thickness = 0, thickness_sigma = 0;                // h_s [m]
  int points = 0;                                           // bins with z′ <= h/2 that were fitted
  std::string no_estimate;                                  // "" for an estimate
};

// (5.5) on one profile: depths z′ and velocities v_t [SI] of a layer of local height h, with the
// exponential_profile fitting model (its upper-half and h > 5d rules); NaN velocities are skipped.
ExponentialProfileEstimate fit_exponential_profile(const std::vector<double>& depth, const std::vector<double>& velocity,
                                                   double height, double grain_diameter, const Registry& registry);

struct ShearBandOptions {
  double friction = 0.29;  // μ, fixed in steps 3–6 (the thesis's DEM value)
};

// Runs steps 1–6 on the analysis table of `label` (columns slope, height, mean_velocity, position,
// bin_start, bin_length, [position × bin]) and the depth profiles at the same positions: writes
// /analysis/shear_band/..., /fits/shear_band/<model>, summary entries shear_band/... and the
// figures of §5.3 (5.5, 5.6, 5.7(b), 5.8, 5.9, 5.10).
void run_shear_band(const DataTable& analysis, const DepthProfiles& depth, const ShearBandOptions& options,
                    const std::vector<DerivedValue>& derived, const Registry& registry, OutputFile& out,
                    std::vector<Figure>& figures, std::vector<SummaryEntry>& summary);

}  // namespace vibroheap
