// Requirement (issue 2): the excitation plugins give the plate motion the thesis
// prescribes — sinusoidal exact after its ramp, random_acoustic with the RMS and band it is asked
// for and reproducible from its seed, seismic_decay reproducing (6.22) and T_seis — and their z, ż,
// z̈ are mutually consistent derivatives.

#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "random_acoustic.hpp"
#include "seismic_decay.hpp"
#include "sinusoidal.hpp"
#include "vibroheap/app/plugins.hpp"
#include "vibroheap/config/study_file.hpp"

namespace vibroheap {
namespace {

// Builds an excitation the way a study does: TOML table → schema → factory.
std::unique_ptr<Excitation> make(const std::string& toml, std::uint64_t seed = 1) {
  static const Registry registry = [] {
    Registry r;
    register_excitations(r);
    return r;
  }();
  const StudyFile f = parse_study_text(toml, "test.toml");
  Diagnostics problems;
  const ParameterSet p = resolve_plugin(f.root, PluginKind::kExcitation, "excitation", registry, problems);
  if (!problems.empty()) throw ConfigError(problems);
  return registry.create<Excitation>(p, seed);
}

TEST(Sinusoidal, EqualsASinAfterTheRampTo1e12) {
  const double A = 0.04e-3, f = 200.0, w = 2 * kPi * f;
  auto e = make("type = \"sinusoidal\"\namplitude = 0.04\nfrequency = 200\nramp_time = 0.25\n");
  for (int i = 0; i <= 2000; ++i) {
    const double t = 1e-4 * i + 1e-7;  // 0.2 s of steady vibration, off the sample grid
    const BaseMotion m = e->motion(t);
    EXPECT_NEAR(m.position, A * std::sin(w * t), 1e-12 * A);
    EXPECT_NEAR(m.velocity, A * w * std::cos(w * t), 1e-12 * A * w);
    EXPECT_NEAR(m.acceleration, -A * w * w * std::sin(w * t), 1e-12 * A * w * w);
  }
  EXPECT_NEAR(e->vibration_velocity(0.1), A * w, 1e-15);
  EXPECT_NEAR(e->gamma(0.1), A * w * w / 9.8, 1e-12);
  EXPECT_NEAR(e->gamma(0.1), 6.445, 1e-3);  // "Γ = 6" in the thesis (§2.1, §4.2)
}

TEST(Sinusoidal, RampsLinearlyFromRestOverTa) {
  auto e = make("type = \"sinusoidal\"\nramp_time = 0.25\n");
  EXPECT_DOUBLE_EQ(e->start_time(), -0.25);
  const BaseMotion before = e->motion(-0.3);
  EXPECT_EQ(before.position, 0.0);
  EXPECT_EQ(before.velocity, 0.0);
  EXPECT_NEAR(e->vibration_velocity(-0.125), 0.5 * e->vibration_velocity(0.0), 1e-15);
  EXPECT_NEAR(e->gamma(-0.0625), 0.75 * e->gamma(0.0), 1e-12);
}

// Central differences of z and ż reproduce ż and z̈ (ramped, random and decaying signals alike).
void expect_consistent_derivatives(const Excitation& e, double t0, double t1, double scale_v, double scale_a) {
  const double h = 1e-7;
  for (int i = 0; i <= 400; ++i) {
    const double t = t0 + (t1 - t0) * (i + 0.37) / 401.0;
    const BaseMotion m = e.motion(t), p = e.motion(t + h), n = e.motion(t - h);
    EXPECT_NEAR((p.position - n.position) / (2 * h), m.velocity, 1e-5 * scale_v) << "t = " << t;
    EXPECT_NEAR((p.velocity - n.velocity) / (2 * h), m.acceleration, 1e-5 * scale_a) << "t = " << t;
  }
}

TEST(Excitations, PositionVelocityAccelerationAreConsistent) {
  auto s = make("type = \"sinusoidal\"\nramp_time = 0.25\n");
  expect_consistent_derivatives(*s, -0.26, 0.05, s->vibration_velocity(0), s->gamma(0) * 9.8);
  auto r = make("type = \"random_acoustic\"\ngamma_rms = 2.0\nramp_time = 0.1\nband_low = 50\nband_high = 400\n");
  expect_consistent_derivatives(*r, -0.12, 0.1, r->vibration_velocity(0), r->gamma(0) * 9.8);
  auto q = make("type = \"seismic_decay\"\nsource = \"direct\"\npeak_velocity = 0.05\nquality_factor = 20\n");
  expect_consistent_derivatives(*q, 0.01, 1.0, 0.05, 0.05 * 2 * kPi * 20);
}

// Radix-2 FFT (in place), enough to measure where a sampled signal's power lies.
void fft(std::vector<std::complex<double>>& a) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::complex<double> wl = std::polar(1.0, -2 * kPi / double(len));
    for (std::size_t i = 0; i < n; i += len) {
      std::complex<double> w = 1;
      for (std::size_t k = 0; k < len / 2; ++k, w *= wl) {
        const auto u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
      }
    }
  }
}

TEST(RandomAcoustic, MeasuredRmsAndBandMatchTheParameters) {
  const double f_lo = 100, f_hi = 500, gamma_rms = 3.0, g = 9.8;
  auto e = make("type = \"random_acoustic\"\nband_low = 100\nband_high = 500\ngamma_rms = 3.0\n", 42);
  const std::size_t n = 1u << 17;
  const double fs = 4096.0;  // 32 s of signal
  std::vector<std::complex<double>> spectrum(n);
  double sum_a2 = 0, sum_v2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = double(i) / fs;
    const BaseMotion m = e->motion(t);
    sum_a2 += m.acceleration * m.acceleration;
    sum_v2 += m.velocity * m.velocity;
    const double hann = 0.5 - 0.5 * std::cos(2 * kPi * double(i) / double(n));
    spectrum[i] = hann * m.acceleration;
  }
  const double rms_a = std::sqrt(sum_a2 / double(n)), rms_v = std::sqrt(sum_v2 / double(n));
  EXPECT_NEAR(rms_a / (gamma_rms * g), 1.0, 0.01) << "measured RMS acceleration " << rms_a;
  // The equivalent sinusoid has the same RMS velocity: v_vib = √2 v_rms.
  EXPECT_NEAR(e->vibration_velocity(1.0) / (std::sqrt(2.0) * rms_v), 1.0, 0.01);
  EXPECT_NEAR(e->gamma(1.0), std::sqrt(2.0) * gamma_rms, 1e-12);

  fft(spectrum);
  double inside = 0, total = 0;
  for (std::size_t k = 1; k < n / 2; ++k) {
    const double f = double(k) * fs / double(n), p = std::norm(spectrum[k]);
    total += p;
    if (f >= f_lo - 1.0 && f <= f_hi + 1.0) inside += p;  // ±1 Hz: the Hann window's main lobe
  }
  EXPECT_GT(inside / total, 0.9999) << "power outside [" << f_lo << ", " << f_hi << "] Hz";
  // Flat in the band: the lower and upper halves carry equal power within 10 %.
  double lower = 0, upper = 0;
  for (std::size_t k = 1; k < n / 2; ++k) {
    const double f = double(k) * fs / double(n), p = std::norm(spectrum[k]);
    if (f >= f_lo && f < 300) lower += p;
    if (f >= 300 && f <= f_hi) upper += p;
  }
  EXPECT_NEAR(lower / upper, 1.0, 0.1);
}

TEST(RandomAcoustic, SameSeedSameSignalOtherSeedOtherSignal) {
  const std::string toml = "type = \"random_acoustic\"\nrms_acceleration = 20.0\n";
  auto a = make(toml, 7), b = make(toml, 7), c = make(toml, 8);
  double max_diff = 0;
  for (int i = 0; i < 1000; ++i) {
    const double t = 1e-4 * i;
    EXPECT_EQ(a->motion(t).position, b->motion(t).position);
    EXPECT_EQ(a->motion(t).acceleration, b->motion(t).acceleration);
    max_diff = std::max(max_diff, std::abs(a->motion(t).acceleration - c->motion(t).acceleration));
  }
  EXPECT_GT(max_diff, 1.0);
}

TEST(SeismicDecay, ItokawaImpactReproducesEquation622AndTseis) {
  auto e = make("type = \"seismic_decay\"\n");  // table 6.1 defaults, 4 m impactor
  EXPECT_NEAR(e->vibration_velocity(0.0) / 5.7e-2, 1.0, 0.01) << "v_vib(0) = " << e->vibration_velocity(0.0);
  const auto& decay = dynamic_cast<const SeismicDecay&>(*e);
  EXPECT_NEAR(decay.decay_time(), 2000.0 / (2 * kPi * 20.0), 1e-12);
  EXPECT_NEAR(decay.decay_time(), 15.9, 0.05);
  // T_seis is the 1/e time of v_vib (thesis §6.4).
  EXPECT_NEAR(e->vibration_velocity(decay.decay_time()) / e->vibration_velocity(0.0), std::exp(-1.0), 1e-12);
  // Γ g = v_vib ω.
  EXPECT_NEAR(e->gamma(3.0) * 1e-4, e->vibration_velocity(3.0) * 2 * kPi * 20.0, 1e-12);
}

TEST(SeismicDecay, ImpactorSizeEntersAsDiameterToTheThreeHalves) {
  auto small = make("type = \"seismic_decay\"\nimpactor_diameter = 1.0\n");
  auto big = make("type = \"seismic_decay\"\nimpactor_diameter = 4.0\n");
  EXPECT_NEAR(big->vibration_velocity(0) / small->vibration_velocity(0), 8.0, 1e-12);
}

TEST(SeismicDecay, DirectModeTakesVelocityOrGamma) {
  auto v = make("type = \"seismic_decay\"\nsource = \"direct\"\npeak_velocity = 0.057\n");
  EXPECT_DOUBLE_EQ(v->vibration_velocity(0.0), 0.057);
  auto g = make("type = \"seismic_decay\"\nsource = \"direct\"\ngamma0 = 10.0\ngravity = 9.8\n");
  EXPECT_NEAR(g->gamma(0.0), 10.0, 1e-12);
  EXPECT_THROW(make("type = \"seismic_decay\"\nsource = \"direct\"\n"), ConfigError);
  EXPECT_THROW(make("type = \"seismic_decay\"\npeak_velocity = 0.1\n"), ConfigError);
}

TEST(SquareWave, DerivativesAreConsistentAndVibrationVelocityIsThePeakPlateVelocity) {
  // The example excitation of docs/writing-plugins.md, a plugin in one file.
  auto e = make("type = \"square_wave\"\nsharpness = 5.0\nramp_time = 0.05\n");
  const double A = 0.04e-3, w = 2 * kPi * 200;
  expect_consistent_derivatives(*e, -0.06, 0.02, e->vibration_velocity(0), e->gamma(0) * 9.8);
  double peak_v = 0, peak_a = 0, peak_z = 0;
  for (int i = 0; i < 100000; ++i) {
    const BaseMotion m = e->motion(0.01 + i * 5e-3 / 100000);
    peak_v = std::max(peak_v, std::abs(m.velocity));
    peak_a = std::max(peak_a, std::abs(m.acceleration));
    peak_z = std::max(peak_z, std::abs(m.position));
  }
  EXPECT_NEAR(peak_z / A, 1.0, 1e-9);
  EXPECT_NEAR(e->vibration_velocity(0.0), A * w * 5 / std::tanh(5.0), 1e-15);
  EXPECT_NEAR(peak_v / e->vibration_velocity(0.0), 1.0, 1e-6);
  EXPECT_NEAR(e->gamma(0.0) * 9.8 / peak_a, 1.0, 1e-3);
  EXPECT_GT(e->max_frequency(), 3 * 200.0) << "a sharp square wave has harmonics";
  EXPECT_NEAR(e->vibration_velocity(-0.025) / e->vibration_velocity(0.0), 0.5, 1e-12) << "half-way through the ramp";
  // Small k: the sinusoid of the same amplitude.
  auto soft = make("type = \"square_wave\"\nsharpness = 0.001\nramp_time = 0.0\n");
  auto sine = make("type = \"sinusoidal\"\nramp_time = 0.0\n");
  for (double t : {0.0011, 0.0023, 0.0037}) EXPECT_NEAR(soft->motion(t).position, sine->motion(t).position, 1e-6 * A);  // O(k²)
  EXPECT_DOUBLE_EQ(soft->max_frequency(), 200.0);
}

}  // namespace
}  // namespace vibroheap
