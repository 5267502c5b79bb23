// The array filter (math/array_filter.hpp) on generated data whose truth the filter never sees:
//  - closed-form motions (each rate component a sine, so omega(t) and alpha(t) = d omega / dt are known
//  exactly;
//    a constant-alpha reversal through zero; a slow spin-up to a steady low rate), readings from the forward
//    model f_i = a_c + alpha x r_i + omega x (omega x r_i) written out here, plus seeded white noise;
//  - random motions drawn from the filter's own state-space model, where the posterior Cramér-Rao bound
//  (Tichavsky,
//    Muravchik & Nehorai, IEEE TSP 46(5), 1998, eq. 21-22 for linear-Gaussian dynamics) is computed in this
//    file from the Fisher information of the measurement model (Skog et al., IEEE TSP 2016, eq. 14: sum_i
//    H_i^T H_i / sigma^2 at the true state) and the dynamics, in information form, independently of the
//    filter's covariance code.
// Geometries: the seed's 100 mm cube (four sensors, 5 mg per axis at 200 Hz) and the MIMU4444 board (eight
// sensors at +-9.45 mm, +-1 mm; tests/data/array/mimu4444_positions_m.csv from Carlsson et al.'s repository,
// MIT; 62.5 Hz; 0.02 m/s^2 per axis, the still-pose scatter of ../shared/data/array/mimu4444 segments.json
// "acc_std_max").
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "math/accel_array.hpp"
#include "math/array_filter.hpp"

namespace {

using tn::math::ArrayFilter;
using tn::math::ArrayFilterError;
using tn::math::ArrayFilterParams;
using Vec3d = Eigen::Vector3d;
using Mat3d = Eigen::Matrix3d;
using Filter4 = ArrayFilter<double, 4>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.80665;
constexpr double kCubeDt_s = 0.005;            // 200 Hz
constexpr double kCubeSigma_mps2 = 5e-3 * kG;  // 5 mg per axis
constexpr double kMimuDt_s = 0.016;            // 62.5 Hz
constexpr double kMimuSigma_mps2 = 0.02;

template <int N>
std::array<Vec3d, N> Forward(const std::array<Vec3d, N>& r, const Vec3d& a, const Vec3d& alpha,
                             const Vec3d& w) {
  std::array<Vec3d, N> f;
  for (int i = 0; i < N; ++i) {
    const Vec3d& ri = r[static_cast<size_t>(i)];
    f[static_cast<size_t>(i)] = a + alpha.cross(ri) + w.cross(w.cross(ri));
  }
  return f;
}

std::array<Vec3d, 4> Cube() {
  const double s = 0.05;
  return {Vec3d(-s, -s, s), Vec3d(s, s, s), Vec3d(s, -s, -s), Vec3d(-s, s, -s)};
}

std::array<Vec3d, 8> Mimu() {
  std::array<Vec3d, 8> r{};
  std::ifstream f(std::string(TETRANAV_TEST_DATA_DIR) + "/array/mimu4444_positions_m.csv");
  std::string line;
  std::getline(f, line);  // header x_m,y_m,z_m
  for (auto& p : r) {
    char c1 = 0, c2 = 0;
    f >> p.x() >> c1 >> p.y() >> c2 >> p.z();
  }
  return r;
}

template <int N>
std::array<Vec3d, N> Centred(std::array<Vec3d, N> r) {
  Vec3d c = Vec3d::Zero();
  for (const auto& p : r) c += p;
  c /= N;
  for (auto& p : r) p -= c;
  return r;
}

// The bottom chips' rotation on the MIMU4444 board (README of the shared data): a bottom chip reads R v.
Mat3d BottomChip() {
  Mat3d R;
  R << 0, -1, 0, -1, 0, 0, 0, 0, -1;
  return R;
}

// The filter told the sensors' noise and how fast alpha may change (rad/s^2 per sqrt(s)).
ArrayFilterParams<double> Params(double sigma_mps2, double alpha_walk) {
  ArrayFilterParams<double> p;
  p.accel_noise_mps2 = sigma_mps2;
  p.alpha_walk_radps2_per_rts = alpha_walk;
  p.initial_alpha_sigma_radps2 = 10.0;
  return p;
}
ArrayFilterParams<double> CubeParams() { return Params(kCubeSigma_mps2, 30.0); }
// The four readings as the columns of F (3 x 4), in scalar S: W = F P.
template <typename S, typename Readings>
Eigen::Matrix<S, 3, 4> AsColumns(const Readings& f) {
  Eigen::Matrix<S, 3, 4> F;
  for (int i = 0; i < 4; ++i) F.col(i) = f[static_cast<size_t>(i)].template cast<S>();
  return F;
}
// The same noise figures in float (the unit's filters).
ArrayFilterParams<float> FloatParams(const ArrayFilterParams<double>& pd) {
  ArrayFilterParams<float> pf;
  pf.accel_noise_mps2 = static_cast<float>(pd.accel_noise_mps2);
  pf.alpha_walk_radps2_per_rts = static_cast<float>(pd.alpha_walk_radps2_per_rts);
  pf.initial_alpha_sigma_radps2 = static_cast<float>(pd.initial_alpha_sigma_radps2);
  return pf;
}
ArrayFilterParams<double> MimuParams() { return Params(kMimuSigma_mps2, 300.0); }

// The algebraic decoder (math/accel_array.hpp) with its documented floors (docs/accel_array.md "Parameters"):
// 3 sigma of an entry of M, 3 sigma sqrt(sum_i P_ik^2) / sqrt(2), and that times dt for the prediction.
template <int N>
tn::math::AccelArrayDecoder<double, N> DocumentedDecoder(const std::array<Vec3d, N>& r, double sigma,
                                                         double dt) {
  auto d = tn::math::AccelArrayDecoder<double, N>::Create(r);
  EXPECT_TRUE(d.ok());
  auto dp = d->params();
  dp.omega_sq_floor_radps2 = 3 * sigma * d->P().colwise().norm().maxCoeff() / std::sqrt(2.0);
  dp.prediction_floor_radps = dp.omega_sq_floor_radps2 * dt;
  d.value().set_params(dp);
  return d.value();
}

// Closed-form motion: omega_k(t) = A_k sin(2 pi f_k t) (zero at t = 0: the filter starts at rest), alpha its
// derivative; the centroid feels gravity plus a sinusoidal acceleration.
struct Sines {
  Vec3d amp_radps, freq_hz;
  Vec3d Omega(double t) const {
    Vec3d w;
    for (int k = 0; k < 3; ++k) w(k) = amp_radps(k) * std::sin(2 * kPi * freq_hz(k) * t);
    return w;
  }
  Vec3d Alpha(double t) const {
    Vec3d a;
    for (int k = 0; k < 3; ++k)
      a(k) = amp_radps(k) * 2 * kPi * freq_hz(k) * std::cos(2 * kPi * freq_hz(k) * t);
    return a;
  }
  static Vec3d Accel(double t) {
    return Vec3d(2 * std::sin(3 * t), -1.5 * std::cos(2 * t), -kG + std::sin(5 * t));
  }
};

// The readings of the closed-form motion at t with white noise of sigma per axis.
template <int N>
std::array<Vec3d, N> NoisyReadings(const std::array<Vec3d, N>& rc, const Sines& m, double t, double sigma,
                                   std::mt19937_64& rng) {
  std::normal_distribution<double> n01;
  auto f = Forward<N>(rc, Sines::Accel(t), m.Alpha(t), m.Omega(t));
  for (auto& v : f) v += sigma * Vec3d(n01(rng), n01(rng), n01(rng));
  return f;
}

struct RunStats {
  double rms_omega_radps = 0;  // vector RMS error
  double sign_right = 0;       // fraction of samples with |omega| > min_rate where omega_est . omega > 0
  double rms_alpha_radps2 = 0;
};

// Runs the filter (and, when given, the algebraic decoder on the same readings) over a closed-form motion.
template <int N>
RunStats RunSines(const std::array<Vec3d, N>& r, const ArrayFilterParams<double>& params, const Sines& m,
                  double dt, double sigma, double duration_s, double min_rate_radps, unsigned seed,
                  RunStats* decoder = nullptr) {
  auto filt = ArrayFilter<double, N>::Create(r, nullptr, params);
  EXPECT_TRUE(filt.ok());
  const auto rc = Centred<N>(r);
  std::mt19937_64 rng(seed);
  auto dec = DocumentedDecoder<N>(r, sigma, dt);
  RunStats s, sd;
  long n = 0, n_fast = 0, right = 0, right_dec = 0;
  const long steps = static_cast<long>(duration_s / dt);
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const Vec3d w = m.Omega(t), al = m.Alpha(t);
    const auto f = NoisyReadings<N>(rc, m, t, sigma, rng);
    auto o = filt.value().Update(f, nullptr, k == 0 ? 0.0 : dt);
    EXPECT_TRUE(o.ok());
    s.rms_omega_radps += (o->omega_radps - w).squaredNorm();
    s.rms_alpha_radps2 += (o->alpha_radps2 - al).squaredNorm();
    ++n;
    const bool fast = w.norm() > min_rate_radps;
    if (fast) {
      ++n_fast;
      if (o->omega_radps.dot(w) > 0) ++right;
    }
    if (decoder != nullptr) {
      auto d = dec.Decode(f, k == 0 ? 0.0 : dt);
      EXPECT_TRUE(d.ok());
      sd.rms_omega_radps += (d->omega_radps - w).squaredNorm();
      sd.rms_alpha_radps2 += (d->alpha_radps2 - al).squaredNorm();
      if (fast && d->omega_radps.dot(w) > 0) ++right_dec;
    }
  }
  const double nn = static_cast<double>(n);
  s.rms_omega_radps = std::sqrt(s.rms_omega_radps / nn);
  s.rms_alpha_radps2 = std::sqrt(s.rms_alpha_radps2 / nn);
  s.sign_right = static_cast<double>(right) / static_cast<double>(n_fast);
  if (decoder != nullptr) {
    sd.rms_omega_radps = std::sqrt(sd.rms_omega_radps / nn);
    sd.rms_alpha_radps2 = std::sqrt(sd.rms_alpha_radps2 / nn);
    sd.sign_right = static_cast<double>(right_dec) / static_cast<double>(n_fast);
    *decoder = sd;
  }
  return s;
}

// Measurement Fisher information of one sample (Skog et al. 2016): sum over sensors of H_i^T H_i / sigma^2 at
// the true state, H_i = d f_i / d(omega, alpha, a_c), derived here by central differences of the forward
// model (not the filter's analytic Jacobian), plus the gyros' I / sigma_g^2 on omega.
template <int N>
Eigen::Matrix<double, 9, 9> FisherInformation(const std::array<Vec3d, N>& rc, const Vec3d& w, const Vec3d& al,
                                              const Vec3d& a, double sigma, int gyros = 0,
                                              double sigma_g = 1) {
  Eigen::Matrix<double, 9, 9> J = Eigen::Matrix<double, 9, 9>::Zero();
  Eigen::Matrix<double, 9, 1> x;
  x << w, al, a;
  for (int i = 0; i < N; ++i) {
    Eigen::Matrix<double, 3, 9> H;
    for (int c = 0; c < 9; ++c) {
      const double h = 1e-5;
      Eigen::Matrix<double, 9, 1> xp = x, xm = x;
      xp(c) += h;
      xm(c) -= h;
      const std::array<Vec3d, 1> ri = {rc[static_cast<size_t>(i)]};
      const Vec3d fp = Forward<1>(ri, xp.segment<3>(6), xp.segment<3>(3), xp.segment<3>(0))[0];
      const Vec3d fm = Forward<1>(ri, xm.segment<3>(6), xm.segment<3>(3), xm.segment<3>(0))[0];
      H.col(c) = (fp - fm) / (2 * h);
    }
    J += H.transpose() * H / (sigma * sigma);
  }
  for (int k = 0; k < 3; ++k) J(k, k) += gyros / (sigma_g * sigma_g);
  return J;
}

// Motion drawn from the filter's state-space model (alpha and a_c random walks, exact discrete noise), M
// runs; returns the filter's omega RMS error (vector, averaged over runs and time) and the posterior CRB of
// the same quantity (square root of the mean trace of the omega block of J^-1), both over t >= t_from_s.
template <int N>
void FilterVersusPcrb(const std::array<Vec3d, N>& r, const ArrayFilterParams<double>& p, double dt, int steps,
                      int runs, int from_step, double* rms, double* crb, double* pcrb) {
  const auto rc = Centred<N>(r);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;
  const double qa = p.alpha_walk_radps2_per_rts * p.alpha_walk_radps2_per_rts;
  const double qf = p.accel_walk_mps2_per_rts * p.accel_walk_mps2_per_rts;
  // Per axis, the (omega, alpha) noise over a step is q [dt^3/3, dt^2/2; dt^2/2, dt]: drawn with its Cholesky
  // factor.
  Eigen::Matrix2d Q2;
  Q2 << qa * dt * dt * dt / 3, qa * dt * dt / 2, qa * dt * dt / 2, qa * dt;
  const Eigen::Matrix2d L = Q2.llt().matrixL();
  std::vector<Eigen::Matrix<double, 9, 9>> mean_info(static_cast<size_t>(steps),
                                                     Eigen::Matrix<double, 9, 9>::Zero());
  double sq = 0;
  long n = 0;
  // Dynamics of the bound: F and Q as in the model, prior information J_0 = P_0^-1.
  Eigen::Matrix<double, 9, 9> F = Eigen::Matrix<double, 9, 9>::Identity(),
                              Q = Eigen::Matrix<double, 9, 9>::Zero(),
                              J0 = Eigen::Matrix<double, 9, 9>::Zero();
  for (int k = 0; k < 3; ++k) {
    F(k, 3 + k) = dt;
    Q(k, k) = Q2(0, 0);
    Q(k, 3 + k) = Q(3 + k, k) = Q2(0, 1);
    Q(3 + k, 3 + k) = Q2(1, 1);
    Q(6 + k, 6 + k) = qf * dt;
    J0(k, k) = 1 / (p.initial_omega_sigma_radps * p.initial_omega_sigma_radps);
    J0(3 + k, 3 + k) = 1 / (p.initial_alpha_sigma_radps2 * p.initial_alpha_sigma_radps2);
    J0(6 + k, 6 + k) = 1 / (p.initial_accel_sigma_mps2 * p.initial_accel_sigma_mps2);
  }
  double cond_bound = 0;
  for (int run = 0; run < runs; ++run) {
    Eigen::Matrix<double, 9, 9> Jr = J0;
    auto filt = ArrayFilter<double, N>::Create(r, nullptr, p);
    ASSERT_TRUE(filt.ok());
    // Initial truth from the filter's prior: omega ~ N(0, s_w^2 I), alpha ~ N(0, s_a^2 I), a_c ~ (0,0,-g) +-
    // s_f (the filter's prior mean for a_c is 0: start it with the truth's mean by a first update at dt = 0
    // below).
    Vec3d w, al, a;
    for (int k = 0; k < 3; ++k) {
      w(k) = p.initial_omega_sigma_radps * n01(rng);
      al(k) = p.initial_alpha_sigma_radps2 * n01(rng);
      a(k) = p.initial_accel_sigma_mps2 * n01(rng);
    }
    for (int s = 0; s < steps; ++s) {
      if (s > 0) {
        w += al * dt;
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector2d e = L * Eigen::Vector2d(n01(rng), n01(rng));
          w(k) += e(0);
          al(k) += e(1);
          a(k) += std::sqrt(qf * dt) * n01(rng);
        }
      }
      auto f = Forward<N>(rc, a, al, w);
      for (auto& v : f) v += p.accel_noise_mps2 * Vec3d(n01(rng), n01(rng), n01(rng));
      auto o = filt.value().Update(f, nullptr, s == 0 ? 0.0 : dt);
      ASSERT_TRUE(o.ok());
      const Eigen::Matrix<double, 9, 9> info = FisherInformation<N>(rc, w, al, a, p.accel_noise_mps2);
      mean_info[static_cast<size_t>(s)] += info / runs;
      if (s > 0) Jr = (Q + F * Jr.inverse() * F.transpose()).inverse();
      Jr += info;
      if (s >= from_step) {
        sq += (o->omega_radps - w).squaredNorm();
        cond_bound += Jr.inverse().block<3, 3>(0, 0).trace();
        ++n;
      }
    }
  }
  *rms = std::sqrt(sq / static_cast<double>(n));
  *crb = std::sqrt(cond_bound / static_cast<double>(n));
  // Bayesian bound: J_0 = P_0^-1 + E[I_0]; J_{k+1} = (Q + F J_k^-1 F^T)^-1 + E[I_{k+1}].
  Eigen::Matrix<double, 9, 9> J = J0;
  double bound = 0;
  for (int s = 0; s < steps; ++s) {
    if (s > 0) J = (Q + F * J.inverse() * F.transpose()).inverse();
    J += mean_info[static_cast<size_t>(s)];
    if (s >= from_step) bound += J.inverse().block<3, 3>(0, 0).trace();
  }
  *pcrb = std::sqrt(bound / (steps - from_step));
}

// GIVEN the 100 mm cube, 5 mg, 200 Hz, a closed-form three-axis motion up to 720 deg/s that passes through
// zero on every axis; THEN the filter tracks omega with the right sign (also where the algebraic decoder,
// with its documented floors, flips or is unresolved) and a smaller error than the algebraic decoder.
TEST(ArrayFilter, CubeClosedFormMotion) {
  const Sines m{Vec3d(12.6, 8.0, 10.0), Vec3d(0.5, 0.7, 0.3)};
  RunStats dec;
  const RunStats s = RunSines<4>(Cube(), CubeParams(), m, kCubeDt_s, kCubeSigma_mps2, 10.0, 0.1, 1, &dec);
  std::printf(
      "cube closed form: filter omega RMS %.4f rad/s, sign right %.4f, alpha RMS %.3f; decoder %.4f, %.4f, "
      "%.3f\n",
      s.rms_omega_radps, s.sign_right, s.rms_alpha_radps2, dec.rms_omega_radps, dec.sign_right,
      dec.rms_alpha_radps2);
  EXPECT_GE(s.sign_right, 0.999);
  EXPECT_LT(s.rms_omega_radps, 0.5 * dec.rms_omega_radps);
  EXPECT_LT(s.rms_alpha_radps2, dec.rms_alpha_radps2);
}

// GIVEN the MIMU4444 geometry (planar within 2 mm) and its noise at 62.5 Hz, a hand-like motion (up to 23
// rad/s, 1,300 deg/s, 1-4 Hz); THEN the filter keeps the sign where the rate exceeds 500 deg/s in >= 99.5 %
// of the samples, with a vector RMS error far below the algebraic decoder's.
TEST(ArrayFilter, MimuClosedFormMotion) {
  const Sines m{Vec3d(15.0, 12.0, 20.0), Vec3d(1.3, 2.1, 3.7)};
  RunStats dec;
  const RunStats s =
      RunSines<8>(Mimu(), MimuParams(), m, kMimuDt_s, kMimuSigma_mps2, 20.0, 500 * kPi / 180, 2, &dec);
  std::printf(
      "mimu closed form: filter omega RMS %.4f rad/s, sign right %.4f, alpha RMS %.3f; decoder %.4f, %.4f, "
      "%.3f\n",
      s.rms_omega_radps, s.sign_right, s.rms_alpha_radps2, dec.rms_omega_radps, dec.sign_right,
      dec.rms_alpha_radps2);
  EXPECT_GE(s.sign_right, 0.995);
  EXPECT_LT(s.rms_omega_radps, 0.25 * dec.rms_omega_radps);
  // The iterated update (4 Gauss-Newton iterations) on the same readings: no worse, and the sign as well
  // kept.
  auto params = MimuParams();
  params.update_iterations = 4;
  const RunStats it = RunSines<8>(Mimu(), params, m, kMimuDt_s, kMimuSigma_mps2, 20.0, 500 * kPi / 180, 2);
  std::printf("mimu closed form, 4 iterations: omega RMS %.4f rad/s, sign right %.4f\n", it.rms_omega_radps,
              it.sign_right);
  EXPECT_GE(it.sign_right, 0.995);
  EXPECT_LE(it.rms_omega_radps, 1.05 * s.rms_omega_radps);
}

// GIVEN a rotation about a fixed axis that reverses slowly through zero at constant alpha (+2 -> -2 rad/s in
// 16 s on the cube; +3 -> -3 rad/s in 12 s on the MIMU board), started at rest with a spin-up; THEN the
// filter's sign is right in every sample with |omega| > 0.3 rad/s after the reversal, and the algebraic
// decoder (documented floors) loses it in 2 % (cube) and over 20 % (MIMU: 36 %) of them.
TEST(ArrayFilter, SignThroughReversal) {
  constexpr double kSlowAlphaWalk = 10.0;  // rad/s^2 per sqrt(s): the MIMU filter told the motion is slow
  constexpr double kMinRate = 0.3;         // rad/s: samples counted
  for (int geometry = 0; geometry < 2; ++geometry) {
    const bool cube = geometry == 0;
    const double dt = cube ? kCubeDt_s : kMimuDt_s;
    const double sigma = cube ? kCubeSigma_mps2 : kMimuSigma_mps2;
    const double peak = cube ? 2.0 : 3.0, t_up = 1.0, t_rev = cube ? 16.0 : 12.0;
    const Vec3d axis = Vec3d(0.3, -0.5, 0.8).normalized();
    auto rate = [&](double t) {  // spin-up 0 -> peak in t_up, reversal peak -> -peak in t_rev, hold
      if (t < t_up) return peak * t / t_up;
      if (t < t_up + t_rev) return peak - 2 * peak * (t - t_up) / t_rev;
      return -peak;
    };
    auto accel = [&](double t) {
      if (t < t_up) return peak / t_up;
      if (t < t_up + t_rev) return -2 * peak / t_rev;
      return 0.0;
    };
    auto run = [&](auto& estimator, auto&& step) {
      std::mt19937_64 rng(11);
      std::normal_distribution<double> n01;
      long right = 0, counted = 0;
      const double t_end = t_up + t_rev + 1.0;
      for (long k = 0; static_cast<double>(k) * dt <= t_end; ++k) {
        const double t = static_cast<double>(k) * dt;
        const Vec3d w = axis * rate(t);
        std::array<Vec3d, 8> f8{};
        const auto rc4 = Centred<4>(Cube());
        const auto rc8 = Centred<8>(Mimu());
        if (cube) {
          const auto f = Forward<4>(rc4, Vec3d(0, 0, -kG), axis * accel(t), w);
          for (int i = 0; i < 4; ++i) f8[static_cast<size_t>(i)] = f[static_cast<size_t>(i)];
        } else {
          f8 = Forward<8>(rc8, Vec3d(0, 0, -kG), axis * accel(t), w);
        }
        for (auto& v : f8) v += sigma * Vec3d(n01(rng), n01(rng), n01(rng));
        const Vec3d est = step(estimator, f8, k == 0 ? 0.0 : dt);
        if (t > t_up + t_rev / 2 && std::fabs(rate(t)) > kMinRate) {
          ++counted;
          if (est.dot(w) > 0) ++right;
        }
      }
      return static_cast<double>(right) / static_cast<double>(counted);
    };
    double filt_right = 0, dec_right = 0;
    if (cube) {
      auto f = ArrayFilter<double, 4>::Create(Cube(), nullptr, CubeParams()).value();
      auto d = DocumentedDecoder<4>(Cube(), sigma, dt);
      auto first4 = [](const std::array<Vec3d, 8>& a) {
        return std::array<Vec3d, 4>{a[0], a[1], a[2], a[3]};
      };
      filt_right = run(f, [&](auto& e, const std::array<Vec3d, 8>& a, double h) {
        return e.Update(first4(a), nullptr, h)->omega_radps;
      });
      dec_right = run(d, [&](auto& e, const std::array<Vec3d, 8>& a, double h) {
        return e.Decode(first4(a), h)->omega_radps;
      });
    } else {
      auto mp = MimuParams();
      mp.alpha_walk_radps2_per_rts = kSlowAlphaWalk;  // a slow motion: the model says so
      auto f = ArrayFilter<double, 8>::Create(Mimu(), nullptr, mp).value();
      auto d = DocumentedDecoder<8>(Mimu(), sigma, dt);
      filt_right = run(f, [&](auto& e, const std::array<Vec3d, 8>& a, double h) {
        return e.Update(a, nullptr, h)->omega_radps;
      });
      dec_right = run(
          d, [&](auto& e, const std::array<Vec3d, 8>& a, double h) { return e.Decode(a, h)->omega_radps; });
    }
    std::printf("%s reversal: sign right after the reversal: filter %.4f, algebraic decoder %.4f\n",
                cube ? "cube" : "mimu", filt_right, dec_right);
    EXPECT_EQ(filt_right, 1.0) << (cube ? "cube" : "mimu");
    EXPECT_LT(dec_right, cube ? 0.99 : 0.8) << (cube ? "cube" : "mimu");
  }
}

// GIVEN a slow spin-up (0.05 rad/s^2) to a steady 0.2 rad/s (11.5 deg/s, below the algebraic decoder's noise
// floor on the cube: it reads ~+50 deg/s of bias there, docs/accel_array.md "Noise study"); THEN the filter's
// mean |omega| over the steady part is within 0.02 rad/s of the truth, and its bias is below a fifth of the
// decoder's.
TEST(ArrayFilter, LowRateBiasBelowAlgebraicDecoder) {
  auto filt = ArrayFilter<double, 4>::Create(Cube(), nullptr, CubeParams()).value();
  auto dec = DocumentedDecoder<4>(Cube(), kCubeSigma_mps2, kCubeDt_s);
  const auto rc = Centred<4>(Cube());
  const Vec3d axis = Vec3d(1, 2, 2) / 3.0;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01;
  double sum_f = 0, sum_d = 0;
  long n = 0;
  const double rate = 0.2, ramp_s = 4.0, end_s = 20.0;
  for (long k = 0; static_cast<double>(k) * kCubeDt_s <= end_s; ++k) {
    const double t = static_cast<double>(k) * kCubeDt_s;
    const double wr = t < ramp_s ? rate * t / ramp_s : rate;
    const Vec3d w = axis * wr, al = axis * (t < ramp_s ? rate / ramp_s : 0.0);
    auto f = Forward<4>(rc, Vec3d(0, 0, -kG), al, w);
    for (auto& v : f) v += kCubeSigma_mps2 * Vec3d(n01(rng), n01(rng), n01(rng));
    const double h = k == 0 ? 0.0 : kCubeDt_s;
    const Vec3d wf = filt.Update(f, nullptr, h)->omega_radps;
    const Vec3d wd = dec.Decode(f, h)->omega_radps;
    if (t > ramp_s + 2.0) {
      sum_f += wf.norm();
      sum_d += wd.norm();
      ++n;
    }
  }
  const double bias_f = sum_f / static_cast<double>(n) - rate, bias_d = sum_d / static_cast<double>(n) - rate;
  std::printf("low rate 0.2 rad/s: mean |omega| bias: filter %+.4f rad/s, algebraic decoder %+.4f rad/s\n",
              bias_f, bias_d);
  EXPECT_LT(std::fabs(bias_f), 0.02);
  EXPECT_LT(std::fabs(bias_f), 0.2 * std::fabs(bias_d));
}

// GIVEN motions drawn from the filter's own model (so that the posterior CRB is a true lower bound of the
// mean square error); THEN the filter's omega RMS error lies between the bound (less Monte-Carlo scatter) and
// twice it, on the cube and on the MIMU4444 geometry.
TEST(ArrayFilter, WithinTwiceCramerRaoBound) {
  struct Case {
    const char* name;
    double alpha_walk;
    int iterations;
  };
  for (const Case& c : {Case{"cube", 30.0, 1}, Case{"mimu", 10.0, 1}, Case{"mimu", 100.0, 1},
                        Case{"mimu", 300.0, 1}, Case{"cube", 30.0, 4}, Case{"mimu", 300.0, 4}}) {
    const bool cube = c.name[0] == 'c';
    double rms = 0, crb = 0, pcrb = 0;
    if (cube) {
      auto p = CubeParams();
      p.alpha_walk_radps2_per_rts = c.alpha_walk;
      p.update_iterations = c.iterations;
      FilterVersusPcrb<4>(Cube(), p, kCubeDt_s, 400, 40, 100, &rms, &crb, &pcrb);
    } else {
      auto p = MimuParams();
      p.alpha_walk_radps2_per_rts = c.alpha_walk;
      p.update_iterations = c.iterations;
      FilterVersusPcrb<8>(Mimu(), p, kMimuDt_s, 150, 40, 30, &rms, &crb, &pcrb);
    }
    std::printf(
        "%s, alpha walk %g, %d iteration(s): filter omega RMS %.5f rad/s, CRB along the trajectories %.5f "
        "(ratio %.3f), Bayesian CRB %.5f (ratio %.3f)\n",
        c.name, c.alpha_walk, c.iterations, rms, crb, rms / crb, pcrb, rms / pcrb);
    EXPECT_LT(rms, 2.0 * crb) << c.name << " " << c.alpha_walk;
    EXPECT_GT(rms, 0.8 * crb) << c.name << " " << c.alpha_walk;
    EXPECT_GT(rms, 0.8 * pcrb) << c.name << " " << c.alpha_walk;
  }
}

// GIVEN the MIMU4444 array with the four bottom chips rotated (they read R v, the board's layout); THEN the
// filter built with C_body_from_sensor = R^T for them decodes the rotated readings exactly as the aligned
// array.
TEST(ArrayFilter, RotatedSensorsDecodeAsAligned) {
  const auto r = Mimu();
  const auto rc = Centred<8>(r);
  ArrayFilter<double, 8>::Rotations rot;
  for (int i = 0; i < 8; ++i)
    rot[static_cast<size_t>(i)] = (i % 2 == 1) ? Mat3d(BottomChip().transpose()) : Mat3d::Identity();
  auto aligned = ArrayFilter<double, 8>::Create(r, nullptr, MimuParams()).value();
  auto rotated = ArrayFilter<double, 8>::Create(r, &rot, MimuParams()).value();
  const Sines m{Vec3d(15.0, 12.0, 20.0), Vec3d(1.3, 2.1, 3.7)};
  std::mt19937_64 rng(3);
  double worst = 0;
  for (int k = 0; k < 300; ++k) {
    const double t = k * kMimuDt_s;
    const auto f = NoisyReadings<8>(rc, m, t, kMimuSigma_mps2, rng);
    std::array<Vec3d, 8> g = f, fs = f, gs;
    for (int i = 0; i < 8; ++i) {
      const size_t j = static_cast<size_t>(i);
      g[j] = m.Omega(t);
      if (i % 2 == 1) fs[j] = BottomChip() * f[j];
      gs[j] = i % 2 == 1 ? Vec3d(BottomChip() * g[j]) : g[j];
    }
    const double h = k == 0 ? 0.0 : kMimuDt_s;
    const auto a = aligned.Update(f, &g, h);
    const auto b = rotated.Update(fs, &gs, h);
    ASSERT_TRUE(a.ok() && b.ok());
    worst = std::max(worst,
                     (a->omega_radps - b->omega_radps).norm() + (a->alpha_radps2 - b->alpha_radps2).norm());
  }
  EXPECT_LT(worst, 1e-9);
}

// GIVEN the MIMU4444 array with a gyro at each of the eight positions (0.1 deg/s noise each) and a slow
// motion (0.1 rad/s: the centripetal terms, 1e-4 m/s^2, are far below the accelerometer noise, so the rate
// comes from the gyros); THEN the filter fusing all eight gyros is sqrt(8) = 2.83 times less noisy than with
// one gyro (within 15 %), and the fused error matches the filter's own 1-sigma.
TEST(ArrayFilter, GyrosAddUpAsSqrtN) {
  const auto r = Mimu();
  const auto rc = Centred<8>(r);
  const double sigma_g = 0.1 * kPi / 180;
  auto params = MimuParams();
  params.gyro_noise_radps = sigma_g;
  params.alpha_walk_radps2_per_rts =
      2000.0;  // a loose model: each sample's rate rests on that sample's gyros
  double rms[2] = {0, 0}, sigma_reported = 0;
  for (int variant = 0; variant < 2; ++variant) {
    const int gyros = variant == 0 ? 1 : 8;
    // One gyro through the eight inputs: eight copies of gyro 0, each with sqrt(8) sigma_g, carry exactly one
    // gyro's information.
    params.gyro_noise_radps = gyros == 1 ? std::sqrt(8.0) * sigma_g : sigma_g;
    auto filt = ArrayFilter<double, 8>::Create(r, nullptr, params).value();
    std::mt19937_64 rng(9);
    std::normal_distribution<double> n01;
    double sq = 0;
    long n = 0;
    for (int k = 0; k < 3000; ++k) {
      const double t = k * kMimuDt_s;
      const Vec3d w(0.1 * std::sin(t), 0.1 * std::cos(0.7 * t), 0.05),
          al(0.1 * std::cos(t), -0.07 * std::sin(0.7 * t), 0);
      auto f = Forward<8>(rc, Vec3d(0, 0, -kG), al, w);
      std::array<Vec3d, 8> g;
      for (int i = 0; i < 8; ++i) {
        f[static_cast<size_t>(i)] += kMimuSigma_mps2 * Vec3d(n01(rng), n01(rng), n01(rng));
        g[static_cast<size_t>(i)] = w + sigma_g * Vec3d(n01(rng), n01(rng), n01(rng));
      }
      if (gyros == 1) {
        for (int i = 1; i < 8; ++i) g[static_cast<size_t>(i)] = g[0];
      }
      auto o = filt.Update(f, &g, k == 0 ? 0.0 : kMimuDt_s);
      ASSERT_TRUE(o.ok());
      if (k > 100) {
        sq += (o->omega_radps - w).squaredNorm() / 3;
        ++n;
        if (gyros == 8) sigma_reported += o->omega_sigma_radps.squaredNorm() / 3;
      }
    }
    rms[variant] = std::sqrt(sq / static_cast<double>(n));
    if (gyros == 8) sigma_reported = std::sqrt(sigma_reported / static_cast<double>(n));
  }
  std::printf(
      "gyros: per-axis RMS with one gyro %.5f rad/s, with eight %.5f rad/s, ratio %.3f (sqrt 8 = 2.828); "
      "reported sigma %.5f\n",
      rms[0], rms[1], rms[0] / rms[1], sigma_reported);
  EXPECT_NEAR(rms[0] / rms[1], std::sqrt(8.0), 0.15 * std::sqrt(8.0));
  EXPECT_NEAR(sigma_reported / rms[1], 1.0, 0.15);
}

// Bad input: NaN readings, negative dt, bad parameters and coincident positions are refused; a refused sample
// changes nothing.
TEST(ArrayFilter, RejectsBadInput) {
  auto p = CubeParams();
  auto f = ArrayFilter<double, 4>::Create(Cube(), nullptr, p).value();
  std::array<Vec3d, 4> good =
      Forward<4>(Centred<4>(Cube()), Vec3d(0, 0, -kG), Vec3d(1, 0, 0), Vec3d(0, 0, 0));
  ASSERT_TRUE(f.Update(good, nullptr, 0.0).ok());
  const auto x0 = f.state();
  const auto P0 = f.covariance();
  auto bad = good;
  bad[2](1) = std::nan("");
  EXPECT_EQ(f.Update(bad, nullptr, kCubeDt_s).error(), ArrayFilterError::kNonFiniteInput);
  std::array<Vec3d, 4> gyro_bad;
  for (auto& g : gyro_bad) g = Vec3d::Zero();
  gyro_bad[1](0) = INFINITY;
  EXPECT_EQ(f.Update(good, &gyro_bad, kCubeDt_s).error(), ArrayFilterError::kNonFiniteInput);
  EXPECT_EQ(f.Update(good, nullptr, -1.0).error(), ArrayFilterError::kBadTimeStep);
  EXPECT_EQ(f.Update(good, nullptr, std::nan("")).error(), ArrayFilterError::kBadTimeStep);
  EXPECT_EQ(f.state(), x0);
  EXPECT_EQ(f.covariance(), P0);
  auto q = p;
  q.accel_noise_mps2 = 0;
  EXPECT_EQ(Filter4::Create(Cube(), nullptr, q).error(), ArrayFilterError::kBadParams);
  q = p;
  q.alpha_time_constant_s = -1;
  EXPECT_EQ(Filter4::Create(Cube(), nullptr, q).error(), ArrayFilterError::kBadParams);
  for (int iterations : {0, 9}) {
    q = p;
    q.update_iterations = iterations;
    EXPECT_EQ(Filter4::Create(Cube(), nullptr, q).error(), ArrayFilterError::kBadParams);
  }
  std::array<Vec3d, 4> same = {Vec3d(1, 1, 1), Vec3d(1, 1, 1), Vec3d(1, 1, 1), Vec3d(1, 1, 1)};
  EXPECT_EQ(Filter4::Create(same, nullptr, p).error(), ArrayFilterError::kDegenerateLayout);
  auto nanpos = Cube();
  nanpos[0](0) = std::nan("");
  EXPECT_EQ(Filter4::Create(nanpos, nullptr, p).error(), ArrayFilterError::kNonFinitePosition);
  ArrayFilter<double, 4>::Rotations rot;
  for (auto& c : rot) c = Mat3d::Identity();
  rot[3] = -Mat3d::Identity();  // a reflection, det -1
  EXPECT_EQ(Filter4::Create(Cube(), &rot, p).error(), ArrayFilterError::kBadRotation);
}

// Float (as on the unit) follows double on the cube's closed-form motion.
TEST(ArrayFilter, FloatFollowsDouble) {
  auto pd = CubeParams();
  const ArrayFilterParams<float> pf = FloatParams(pd);
  std::array<Eigen::Vector3f, 4> rf;
  for (int i = 0; i < 4; ++i) rf[static_cast<size_t>(i)] = Cube()[static_cast<size_t>(i)].cast<float>();
  auto ff = ArrayFilter<float, 4>::Create(rf, nullptr, pf).value();
  auto fd = ArrayFilter<double, 4>::Create(Cube(), nullptr, pd).value();
  const Sines m{Vec3d(12.6, 8.0, 10.0), Vec3d(0.5, 0.7, 0.3)};
  const auto rc = Centred<4>(Cube());
  std::mt19937_64 rng(4);
  double worst = 0;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * kCubeDt_s;
    const auto f = NoisyReadings<4>(rc, m, t, kCubeSigma_mps2, rng);
    std::array<Eigen::Vector3f, 4> f32;
    for (int i = 0; i < 4; ++i) f32[static_cast<size_t>(i)] = f[static_cast<size_t>(i)].cast<float>();
    const double h = k == 0 ? 0.0 : kCubeDt_s;
    const auto a = fd.Update(f, nullptr, h);
    const auto b = ff.Update(f32, nullptr, static_cast<float>(h));
    ASSERT_TRUE(a.ok() && b.ok());
    worst = std::max(worst, (a->omega_radps - b->omega_radps.cast<double>()).norm());
  }
  std::printf("float vs double: worst omega difference %.2e rad/s\n", worst);
  EXPECT_LT(worst, 2e-3);
}

// The unit's form (ArrayRateFilter: omega and alpha corrected by the decoded W = F P, nine scalar updates)
// against the per-sensor filter above on the same readings: the cube's closed-form three-axis motion, the
// filters told the same noise. THEN both track the truth equally well (the unit's form within 5 % of the
// per-sensor filter's RMS error), their difference is a fraction of that error, and the unit's float form
// follows its double form.
TEST(ArrayRateFilter, AgreesWithPerSensorFilter) {
  const auto pd = CubeParams();
  const ArrayFilterParams<float> pf = FloatParams(pd);
  auto full = Filter4::Create(Cube(), nullptr, pd).value();
  const auto dec = tn::math::AccelArrayDecoder<double, 4>::Create(Cube()).value();
  auto rate_d = tn::math::ArrayRateFilter<double>::Create<4>(dec.P(), pd).value();
  auto rate_f = tn::math::ArrayRateFilter<float>::Create<4>(dec.P().cast<float>().eval(), pf).value();
  const Sines m{Vec3d(12.6, 8.0, 10.0), Vec3d(0.5, 0.7, 0.3)};
  const auto rc = Centred<4>(Cube());
  std::mt19937_64 rng(11);
  double sq_full = 0, sq_rate = 0, sq_diff = 0, worst_f = 0;
  long n = 0, right = 0, fast = 0;
  for (int k = 0; k <= 2000; ++k) {
    const double t = k * kCubeDt_s, h = k == 0 ? 0.0 : kCubeDt_s;
    const auto f = NoisyReadings<4>(rc, m, t, kCubeSigma_mps2, rng);
    const Mat3d W = AsColumns<double>(f) * dec.P();
    const auto a = full.Update(f, nullptr, h);
    const auto b = rate_d.Update(W, h);
    const auto c = rate_f.Update(W.cast<float>(), static_cast<float>(h));
    ASSERT_TRUE(a.ok() && b.ok() && c.ok());
    const Vec3d w = m.Omega(t);
    sq_full += (a->omega_radps - w).squaredNorm();
    sq_rate += (b->omega_radps - w).squaredNorm();
    sq_diff += (a->omega_radps - b->omega_radps).squaredNorm();
    worst_f = std::max(worst_f, (b->omega_radps - c->omega_radps.cast<double>()).norm());
    ++n;
    if (w.norm() > 0.1) {
      ++fast;
      if (c->omega_radps.cast<double>().dot(w) > 0) ++right;
    }
  }
  const double rms_full = std::sqrt(sq_full / n), rms_rate = std::sqrt(sq_rate / n),
               rms_diff = std::sqrt(sq_diff / n);
  std::printf(
      "per-sensor filter omega RMS %.4f rad/s, unit form %.4f, difference %.4f; float vs double worst "
      "%.2e rad/s; sign right %.4f\n",
      rms_full, rms_rate, rms_diff, worst_f, static_cast<double>(right) / static_cast<double>(fast));
  EXPECT_LT(rms_rate, 1.05 * rms_full);
  EXPECT_LT(rms_diff, 0.3 * rms_full);
  EXPECT_LT(worst_f, 2e-3);
  EXPECT_GE(static_cast<double>(right) / static_cast<double>(fast), 0.999);
}

// The unit's form refuses a layout whose spread differs between axes, bad parameters and bad samples (the
// state then unchanged), and restarts at rest.
TEST(ArrayRateFilter, RejectsBadInput) {
  using Rate = tn::math::ArrayRateFilter<double>;
  const auto dec = tn::math::AccelArrayDecoder<double, 4>::Create(Cube()).value();
  auto flat = Cube();
  for (auto& r : flat) r.z() *= 0.5;  // spread in z a quarter of x and y's
  const auto dec_flat = tn::math::AccelArrayDecoder<double, 4>::Create(flat).value();
  EXPECT_EQ(Rate::Create<4>(dec_flat.P(), CubeParams()).error(), ArrayFilterError::kAnisotropicLayout);
  auto bad = CubeParams();
  bad.accel_noise_mps2 = 0;
  EXPECT_EQ(Rate::Create<4>(dec.P(), bad).error(), ArrayFilterError::kBadParams);
  auto f = Rate::Create<4>(dec.P(), CubeParams()).value();
  // The variance of an entry of W: sigma^2 (P^T P)_kk = sigma^2 / (4 (s/2)^2) for the cube of side s.
  EXPECT_NEAR(f.w_var(), kCubeSigma_mps2 * kCubeSigma_mps2 / (4 * 0.05 * 0.05), 1e-12);
  Mat3d W = Mat3d::Zero();
  W(1, 0) = 2.0;  // alpha_z = 1 rad/s^2
  W(0, 1) = -2.0 + 0.0;
  ASSERT_TRUE(f.Update(W, kCubeDt_s).ok());
  const Vec3d w0 = f.omega_radps(), a0 = f.alpha_radps2();
  EXPECT_GT(a0.z(), 0.0);
  Mat3d nan = W;
  nan(2, 2) = std::nan("");
  EXPECT_EQ(f.Update(nan, kCubeDt_s).error(), ArrayFilterError::kNonFiniteInput);
  EXPECT_EQ(f.Update(W, -1.0).error(), ArrayFilterError::kBadTimeStep);
  EXPECT_EQ(f.omega_radps(), w0);
  EXPECT_EQ(f.alpha_radps2(), a0);
  f.Reset();
  EXPECT_EQ(f.alpha_radps2(), Vec3d::Zero());
}

// The unit's scheme: ArrayRateFilter in float correcting with one part of W per sample (alpha, diagonal,
// off-diagonal in turn, as firmware/app/nav/array_filter_decode.cpp does), against the per-sample double
// filter (ArrayFilter, one sensor at a time) on the same readings of the cube's closed-form motion. THEN the
// sign is kept and the RMS error stays within 2.5 times the per-sample filter's (measured 2.1: a third of the
// measurements per sample, and alpha, which carries omega between the centripetal updates, measured only
// every third sample).
TEST(ArrayRateFilter, UnitSchemeAgainstPerSampleFilter) {
  using Part = tn::math::ArrayRateFilter<float>::Part;
  const auto pd = CubeParams();
  const ArrayFilterParams<float> pf = FloatParams(pd);
  auto full = Filter4::Create(Cube(), nullptr, pd).value();
  const auto dec =
      tn::math::AccelArrayDecoder<float, 4>::Create(tn::math::CubeArrayPositions<float>(0.1f)).value();
  auto unit = tn::math::ArrayRateFilter<float>::Create<4>(dec.P(), pf).value();
  const Sines m{Vec3d(12.6, 8.0, 10.0), Vec3d(0.5, 0.7, 0.3)};
  const auto rc = Centred<4>(Cube());
  std::mt19937_64 rng(12);
  constexpr Part kCycle[3] = {Part::kAlpha, Part::kDiagonal, Part::kOffDiagonal};
  double sq_full = 0, sq_unit = 0, sq_alpha_full = 0, sq_alpha_unit = 0;
  long n = 0, right = 0, fast = 0;
  for (int k = 0; k <= 2000; ++k) {
    const double t = k * kCubeDt_s, h = k == 0 ? 0.0 : kCubeDt_s;
    const auto f = NoisyReadings<4>(rc, m, t, kCubeSigma_mps2, rng);
    const Eigen::Matrix3f W = AsColumns<float>(f) * dec.P();
    const auto a = full.Update(f, nullptr, h);
    const auto b = unit.Update(W, static_cast<float>(h), kCycle[k % 3]);
    ASSERT_TRUE(a.ok() && b.ok());
    const Vec3d w = m.Omega(t);
    sq_full += (a->omega_radps - w).squaredNorm();
    sq_unit += (b->omega_radps.cast<double>() - w).squaredNorm();
    sq_alpha_full += (a->alpha_radps2 - m.Alpha(t)).squaredNorm();
    sq_alpha_unit += (b->alpha_radps2.cast<double>() - m.Alpha(t)).squaredNorm();
    ++n;
    if (w.norm() > 0.1) {
      ++fast;
      if (b->omega_radps.cast<double>().dot(w) > 0) ++right;
    }
  }
  const double rms_full = std::sqrt(sq_full / n), rms_unit = std::sqrt(sq_unit / n);
  std::printf(
      "per-sample filter omega RMS %.4f rad/s, alpha %.3f; unit scheme (one part per sample, float) %.4f, "
      "%.3f; sign right %.4f\n",
      rms_full, std::sqrt(sq_alpha_full / n), rms_unit, std::sqrt(sq_alpha_unit / n),
      static_cast<double>(right) / static_cast<double>(fast));
  EXPECT_LT(rms_unit, 2.5 * rms_full);
  EXPECT_GE(static_cast<double>(right) / static_cast<double>(fast), 0.999);
}

}  // namespace
