#pragma once
// The profile-analysis pipeline (thesis §3.1, §3.3.1, §3.3.3, Appendices A–C): from a sequence of
// surface profiles to the quantities the transport laws are fitted to — flux q, local slope S,
// height h, depth-averaged velocity v̄ = q/h and surface velocity v_t0 at analysis positions over
// log-increasing time bins, and the relaxation time τ(t).
//
// Each profile sample stands for the interval between the midpoints to its neighbours (from r = 0
// for the first); for a finite-volume grid these are exactly the cells, so the flux estimator
// returns the solver's time-averaged face flux to round-off at cell faces. At a position inside a
// cell the partial cell counts with its average height: an error of order dr·|Δh|/Δt.

#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

#include "vibroheap/analysis/profile_sequence.hpp"

namespace vibroheap {

// Time bins as pairs of frame indices (first, last). Log bins: edges t₀, t₀ + d, t₀ + d + dg, ...
// with d = first_bin, g = growth (Appendix B: 0.1 s, √2), each edge snapped to the nearest saved
// frame; bins that collapse onto one frame are dropped.
std::vector<std::pair<std::size_t, std::size_t>> log_time_bins(const std::vector<double>& times, double start_time,
                                                               double first_bin, double growth);
// Bins between given edges [s], snapped to frames in the same way.
std::vector<std::pair<std::size_t, std::size_t>> edge_time_bins(const std::vector<double>& times,
                                                                const std::vector<double>& edges);

// (A.7): q(r′) = −1/(r′Δt) ∫₀^{r′} [h(t₂) − h(t₁)] r dr (axisymmetric); planar −1/Δt ∫₀^{x′} Δh dx.
// Positive outward. [m²/s]
double flux_estimate(const ProfileSequence& seq, std::size_t first, std::size_t last, double position);

// Least-squares line through the samples with |r − centre| <= width/2: its slope and its value at
// the centre.
struct WindowFit {
  double slope = std::numeric_limits<double>::quiet_NaN();   // dh/dr
  double height = std::numeric_limits<double>::quiet_NaN();  // line at the centre [m]
  int samples = 0;
};
WindowFit window_fit(const std::vector<double>& r, std::span<const double> h, double centre, double width);

// (B.1)–(B.2): H_ch(t) = (1/r₀)∫₀^{r₀} h dr and τ = H_ch/|dH_ch/dt| (central differences).
std::vector<double> characteristic_height(const ProfileSequence& seq);
std::vector<double> relaxation_time(const ProfileSequence& seq);

// Appendix C: detrend each window by its least-squares line (C.1), correlate the window at t with
// the window shifted by δr at t + Δt_k (C.2), normalised by H′(t) (C.3), locate the peak to
// sub-sample precision (parabola through the best shift and its neighbours), keep lags whose
// peak exceeds the threshold (and lies inside the searched shifts) and average Δr_k/Δt_k weighted
// by f_cc² (C.4). Δt_k = Δt₀ + k·step,
// k = 1..count, each must be a saved frame. A window without structure (a pure linear profile)
// has nothing to track and gives no estimate (NaN). The method follows surface texture — grains
// in DEM or laboratory profiles; smooth continuum profiles have none, so v_t0 is not measured there.
struct SurfaceVelocityOptions {
  double window = 10e-3;     // r_e − r_s [m]
  double lag_offset = 0.0;   // Δt₀ [s]
  double lag_step = 0.02;    // [s] (the laser profiler's frame interval)
  int lag_count = 6;
  double threshold = 0.4;
  double max_shift = 5e-3;   // largest |δr| searched [m]
  double min_contrast = 0.2; // a peak must stand this far above the median f_cc of the searched shifts
};
struct SurfaceVelocity {
  double velocity = std::numeric_limits<double>::quiet_NaN();  // [m/s], positive outward
  double correlation = std::numeric_limits<double>::quiet_NaN();  // f_cc²-weighted mean peak f_cc of the lags used, in [−1, 1]
  int lags_used = 0;
};
SurfaceVelocity surface_velocity(const ProfileSequence& seq, std::size_t frame, double position,
                                 const SurfaceVelocityOptions& options);
// Table C.1's Δt₀ (0.12, 0.08, 0.04, 0.00 s at r = 5, 15, 25, 35 mm) is Δt₀ = max(0, 0.14 s − 4 s/m · r).
double default_lag_offset(double position);

struct ProfileAnalysisOptions {
  std::vector<double> positions{5e-3, 15e-3, 25e-3, 35e-3};  // [m]
  double slope_window = 10e-3;                               // Δr [m]
  std::vector<double> bin_edges;                              // [s]; empty: log bins
  double start_time = 0, first_bin = 0.1, bin_growth = std::sqrt(2.0);
  bool surface_velocity = true;
  SurfaceVelocityOptions pattern;
  std::vector<double> lag_offsets;  // per position; empty: default_lag_offset
};

// Results per (position, bin), stored [positions × bins] so that each position is one row.
struct ProfileAnalysisResult {
  std::vector<double> positions, bin_start, bin_length;
  std::vector<double> slope, height, flux, mean_velocity, surface_velocity, correlation;
  std::vector<double> tau;  // per frame
  std::size_t bins() const { return bin_start.size(); }
};
ProfileAnalysisResult analyze_profiles(const ProfileSequence& seq, const ProfileAnalysisOptions& options);

}  // namespace vibroheap
