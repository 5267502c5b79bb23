// Sign resolution of the accelerometer-array decoder (math/accel_array.hpp) on noisy generated motions: the
// seed's geometry (four sensors on alternate corners of the 100 mm cube, CubeArrayPositions) and noise (5 mg
// white noise per axis on every reading, seeded generator), readings from the closed-form forward model
// AccelArrayForward. The motions are closed form too: the rate follows piecewise-linear ramps about fixed
// axes (alpha constant within a ramp), so omega(t) and alpha(t) are known exactly; the decoder sees only the
// noisy readings and dt.
//
// The floors are the documented rule of thumb (docs/accel_array.md "Parameters"), worked out here by hand for
// this array: P = 100 R^T has column norms sqrt(4 x 5^2) = 10 1/m, so one entry of M = omega omega^T has
// noise 0.0490 m/s^2 x 10 / sqrt(2) = 0.347 (rad/s)^2; the floor is 3 of those, 1.04 (rad/s)^2 (a rate
// of 1.02 rad/s, 58 deg/s), and the prediction floor 3 x 0.347 x 0.005 s = 0.0052 rad/s.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "math/accel_array.hpp"

namespace {

using tn::math::AccelArrayDecoder;
using tn::math::AccelArrayForward;
using tn::math::AccelArrayParams;
using tn::math::AccelArraySign;
using tn::math::CubeArrayPositions;
using Vec3d = Eigen::Vector3d;

constexpr double kDt_s = 0.005;                    // 200 Hz, the unit's array rate
constexpr double kSigma_mps2 = 5e-3 * 9.80665;     // 5 mg per axis
constexpr double kFloor_radps2 = 1.04;             // 3 x 0.347 (rad/s)^2, see the file comment
constexpr double kPredictionFloor_radps = 0.0052;  // 3 x 0.347 x 0.005
constexpr double kFloorRate_radps = 1.0198;        // sqrt(1.04): the floor's rate
constexpr double kFast_radps = 720.0 * 3.14159265358979 / 180.0;

// One piece of a motion: the rate goes linearly from s0 to s1 (rad/s, signed, along `axis`) in duration_s.
struct Ramp {
  double duration_s;
  double s0_radps, s1_radps;
  Vec3d axis;  // unit
};

struct Sample {
  Vec3d omega_radps, alpha_radps2;
};

std::vector<Sample> Generate(const std::vector<Ramp>& ramps) {
  std::vector<Sample> out;
  for (const Ramp& r : ramps) {
    const int n = static_cast<int>(std::lround(r.duration_s / kDt_s));
    const double a = (r.s1_radps - r.s0_radps) / r.duration_s;
    for (int k = 1; k <= n; ++k) {
      const double s = r.s0_radps + (r.s1_radps - r.s0_radps) * k / n;
      out.push_back({s * r.axis, a * r.axis});
    }
  }
  return out;
}

Vec3d RandomAxis(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec3d v;
  do v = Vec3d(n(rng), n(rng), n(rng));
  while (v.norm() < 1e-3);
  return v.normalized();
}

Vec3d Rest() { return Vec3d::UnitZ(); }  // the axis of a zero rate does not matter

// The decoder on the 100 mm cube with the 5 mg floors (default rest_time_s unless given).
template <typename T>
AccelArrayDecoder<T, 4> CubeDecoder(double rest_time_s = -1.0) {
  const auto r = CubeArrayPositions<T>(T(0.1));
  AccelArrayParams<T> p;
  p.omega_sq_floor_radps2 = T(kFloor_radps2);
  p.prediction_floor_radps = T(kPredictionFloor_radps);
  if (rest_time_s >= 0) p.rest_time_s = T(rest_time_s);
  auto made = AccelArrayDecoder<T, 4>::Create(r, nullptr, p);
  EXPECT_TRUE(made.ok());
  return made.ok() ? *made : AccelArrayDecoder<T, 4>();
}

// The four readings for one sample (centroid at rest under gravity) with 5 mg white noise from `rng`.
template <typename T>
std::array<Eigen::Matrix<T, 3, 1>, 4> NoisyReadings(const Sample& m, std::mt19937_64& rng) {
  const auto r = CubeArrayPositions<double>(0.1);
  std::normal_distribution<double> noise(0.0, kSigma_mps2);
  const auto f = AccelArrayForward<double, 4>(r, Vec3d(0, 0, -9.80665), m.alpha_radps2, m.omega_radps);
  std::array<Eigen::Matrix<T, 3, 1>, 4> ft;
  for (std::size_t i = 0; i < 4; ++i) ft[i] = (f[i] + Vec3d(noise(rng), noise(rng), noise(rng))).cast<T>();
  return ft;
}

// What the decoder made of one motion, counted over the samples whose true rate is above the floor's rate.
struct Score {
  long fast = 0;            // samples with |omega_true| > the floor's rate
  long right = 0;           // ... of which omega_est . omega_true > 0
  long resolved_right = 0;  // ... of which the state is kResolved and the sign is right
  long flagged_right = 0;   // ... of which a component is flagged resolved and the sign is right
  long wrong_flagged = 0;   // samples (any rate) with a component flagged resolved and of the wrong sign
  double right_frac() const { return fast ? static_cast<double>(right) / static_cast<double>(fast) : 0.0; }
  double resolved_frac() const {
    return fast ? static_cast<double>(resolved_right) / static_cast<double>(fast) : 0.0;
  }
  double flagged_frac() const {
    return fast ? static_cast<double>(flagged_right) / static_cast<double>(fast) : 0.0;
  }
};

// Runs the decoder (scalar T, as on the unit for float) over the motion with 5 mg noise from `seed`, counting
// only samples from index `from` on. The decoder is built fresh: it assumes it is switched on at rest.
template <typename T>
Score RunDecoder(const std::vector<Sample>& motion, uint64_t seed, std::size_t from = 0) {
  AccelArrayDecoder<T, 4> d = CubeDecoder<T>();
  std::mt19937_64 rng(seed);
  Score s;
  for (std::size_t k = 0; k < motion.size(); ++k) {
    const Sample& m = motion[k];
    const auto ft = NoisyReadings<T>(m, rng);
    auto out = d.Decode(ft, T(kDt_s));
    EXPECT_TRUE(out.ok());
    if (!out.ok() || k < from) continue;
    const Vec3d w = out->omega_radps.template cast<double>();
    bool any = false;
    bool wrong = false;
    for (int c = 0; c < 3; ++c) {
      if (!out->omega_resolved[static_cast<std::size_t>(c)]) continue;
      any = true;
      if ((w(c) < 0) != (m.omega_radps(c) < 0)) wrong = true;
    }
    if (wrong) ++s.wrong_flagged;
    if (m.omega_radps.norm() > kFloorRate_radps) {
      ++s.fast;
      const bool right = w.dot(m.omega_radps) > 0;
      if (right) ++s.right;
      if (right && out->sign == AccelArraySign::kResolved) ++s.resolved_right;
      if (right && any) ++s.flagged_right;
    }
  }
  return s;
}

// Each scenario over several random axes and noise seeds, in float (the unit) and double (tnav decode): the
// sign right, and flagged resolved with the right sign, in >= 95 % of the samples above the floor's rate.
template <typename MakeMotion>
void ExpectTracked(const char* name, MakeMotion make, int trials) {
  for (int trial = 0; trial < trials; ++trial) {
    std::mt19937_64 rng(1000 + static_cast<uint64_t>(trial));
    const std::vector<Sample> motion = Generate(make(rng));
    const uint64_t seed = 77 + static_cast<uint64_t>(trial);
    const Score sf = RunDecoder<float>(motion, seed);
    const Score sd = RunDecoder<double>(motion, seed);
    for (const Score* s : {&sf, &sd}) {
      const char* prec = s == &sf ? "float" : "double";
      ASSERT_GT(s->fast, 100) << name;
      EXPECT_GE(s->right_frac(), 0.95) << name << " trial " << trial << " " << prec;
      EXPECT_GE(s->resolved_frac(), 0.95) << name << " trial " << trial << " " << prec;
      EXPECT_GE(s->flagged_frac(), 0.85) << name << " trial " << trial << " " << prec;
      EXPECT_LE(s->wrong_flagged, s->fast / 100) << name << " trial " << trial << " " << prec;
    }
    std::printf(
        "%s trial %d: sign right %.1f %%, resolved and right %.1f %%, flagged and right %.1f %% (float; "
        "double %.1f %%, %.1f %%, %.1f %%)\n",
        name, trial, 100 * sf.right_frac(), 100 * sf.resolved_frac(), 100 * sf.flagged_frac(),
        100 * sd.right_frac(), 100 * sd.resolved_frac(), 100 * sd.flagged_frac());
  }
}

// GIVEN the array at rest with 5 mg noise for 3 s WHEN it spins up to 720 deg/s (12.6 rad/s^2) and holds
// THEN the fast samples are resolved with the right sign (the case: 0 % resolved before).
TEST(AccelArraySignNoisy, RestThenFastSpin) {
  ExpectTracked(
      "rest then fast spin",
      [](std::mt19937_64& rng) {
        const Vec3d a = RandomAxis(rng);
        return std::vector<Ramp>{
            {3.0, 0, 0, Rest()}, {1.0, 0, kFast_radps, a}, {1.0, kFast_radps, kFast_radps, a}};
      },
      8);
}

// GIVEN fast motions about different axes and of both signs, each ending at rest, with noisy rests of 1-2 s
// between them THEN every motion is tracked.
TEST(AccelArraySignNoisy, RestsBetweenFastMotions) {
  ExpectTracked(
      "rests between fast motions",
      [](std::mt19937_64& rng) {
        const Vec3d a1 = RandomAxis(rng), a2 = RandomAxis(rng), a3 = RandomAxis(rng);
        return std::vector<Ramp>{{1.0, 0, 0, Rest()}, {0.5, 0, 8, a1},     {0.5, 8, 8, a1},
                                 {0.5, 8, 0, a1},     {2.0, 0, 0, Rest()}, {0.4, 0, -10, a2},
                                 {0.5, -10, -10, a2}, {0.4, -10, 0, a2},   {1.5, 0, 0, Rest()},
                                 {0.3, 0, 6, a3},     {0.3, 6, 0, a3},     {1.0, 0, 0, Rest()},
                                 {0.6, 0, 12, a1},    {0.5, 12, 12, a1}};
      },
      6);
}

// GIVEN a resolved rate of 4 rad/s WHEN it reverses slowly (0.5 and 0.25 rad/s^2: 4 and 8 s below the floor's
// rate, where one sample cannot tell the sign) THEN after the reversal the new sign is tracked.
TEST(AccelArraySignNoisy, SlowReversal) {
  for (const double alpha_radps2 : {0.5, 0.25}) {
    ExpectTracked(
        alpha_radps2 > 0.4 ? "slow reversal 0.5 rad/s^2" : "slow reversal 0.25 rad/s^2",
        [alpha_radps2](std::mt19937_64& rng) {
          const Vec3d a = RandomAxis(rng);
          return std::vector<Ramp>{{0.5, 0, 0, Rest()},
                                   {0.5, 0, 4, a},
                                   {0.5, 4, 4, a},
                                   {8.0 / alpha_radps2, 4, -4, a},
                                   {0.5, -4, -4, a}};
        },
        4);
  }
}

// GIVEN 720 deg/s WHEN the rate flips through zero at 12.6 rad/s^2 to -720 deg/s THEN the sign follows it.
TEST(AccelArraySignNoisy, FastFlipThroughZero) {
  ExpectTracked(
      "fast flip through zero",
      [](std::mt19937_64& rng) {
        const Vec3d a = RandomAxis(rng);
        return std::vector<Ramp>{{0.5, 0, 0, Rest()},
                                 {1.0, 0, kFast_radps, a},
                                 {2.0, kFast_radps, -kFast_radps, a},
                                 {0.5, -kFast_radps, -kFast_radps, a}};
      },
      8);
}

// GIVEN the decoder switched on while the array already turns at 8 rad/s (it assumes rest: the sign it
// adopts is a guess) THEN nothing is flagged resolved while that motion lasts; WHEN the array comes to rest
// and spins up again THEN the new motion is resolved with the right sign.
TEST(AccelArraySignNoisy, StartedWhileTurningRecoversAtRest) {
  for (int trial = 0; trial < 6; ++trial) {
    std::mt19937_64 rng(500 + static_cast<uint64_t>(trial));
    const Vec3d a = RandomAxis(rng), b = RandomAxis(rng);
    const std::vector<Ramp> first = {{1.0, 8, 8, a}, {1.0, 8, 0, a}};
    const std::vector<Ramp> all = {
        first[0], first[1], {1.0, 0, 0, Rest()}, {0.5, 0, -8, b}, {1.0, -8, -8, b}};
    const std::size_t n_first = Generate(first).size();
    const std::vector<Sample> motion = Generate(all);
    const uint64_t seed = 31 + static_cast<uint64_t>(trial);
    const Score whole = RunDecoder<float>(motion, seed);
    const Score second = RunDecoder<float>(motion, seed, n_first);
    const long fast_first = whole.fast - second.fast;
    const long resolved_first = whole.resolved_right - second.resolved_right;
    EXPECT_EQ(resolved_first, 0) << "trial " << trial << ": " << fast_first
                                 << " fast samples in the first motion";
    EXPECT_EQ(whole.wrong_flagged, 0) << "trial " << trial;
    EXPECT_GE(second.resolved_frac(), 0.95) << "trial " << trial;
    EXPECT_GE(second.right_frac(), 0.95) << "trial " << trial;
  }
}

// The states themselves (AccelArraySign) along one noisy motion: switched on at rest (resolved), a noisy 100
// s rest (stays resolved: noise at rest must not turn the sign into a guess), a fast spin (resolved), a fast
// flip through zero (held only while the rate is below the floor's rate, never unknown), a stop (resolved
// from rest once the rate has stayed below the floor for rest_time_s, with the reference back at zero).
TEST(AccelArraySignStates, RestSpinFlipStop) {
  std::mt19937_64 rng(9);
  const Vec3d a = RandomAxis(rng);
  const std::vector<Ramp> ramps = {{100.0, 0, 0, Rest()},
                                   {1.0, 0, kFast_radps, a},
                                   {2.0, kFast_radps, -kFast_radps, a},
                                   {1.0, -kFast_radps, 0, a},
                                   {1.0, 0, 0, Rest()}};
  const std::vector<Sample> motion = Generate(ramps);
  const std::size_t rest_end = Generate({ramps[0]}).size();
  const std::size_t flip_from = Generate({ramps[0], ramps[1]}).size();
  const std::size_t flip_to = Generate({ramps[0], ramps[1], ramps[2]}).size();
  const std::size_t stop_at = Generate({ramps[0], ramps[1], ramps[2], ramps[3]}).size();
  AccelArrayDecoder<float, 4> d = CubeDecoder<float>();
  EXPECT_EQ(d.sign_state(), AccelArraySign::kResolved);  // it assumes it is switched on at rest
  std::mt19937_64 nrng(10);
  long unknown = 0, held_at_rest = 0, held_slow = 0, held_fast = 0, slow = 0;
  double max_ref_at_rest = 0;
  std::size_t last_held = 0;
  for (std::size_t k = 0; k < motion.size(); ++k) {
    const Sample& m = motion[k];
    auto out = d.Decode(NoisyReadings<float>(m, nrng), static_cast<float>(kDt_s));
    ASSERT_TRUE(out.ok());
    EXPECT_EQ(out->sign, d.sign_state());
    EXPECT_EQ(d.sign_known(), out->sign != AccelArraySign::kUnknown);
    if (out->sign == AccelArraySign::kUnknown) ++unknown;
    const bool held = out->sign == AccelArraySign::kHeld;
    if (held) last_held = k;
    if (k < rest_end) {
      if (held) ++held_at_rest;
      if (k > 100)
        max_ref_at_rest = std::max(max_ref_at_rest, static_cast<double>(d.omega_ref_radps().norm()));
    } else if (k < stop_at) {
      const double w = m.omega_radps.norm();
      if (k >= flip_from && k < flip_to &&
          w < 0.5 * kFloorRate_radps) {  // the flip, deep below the floor's rate
        ++slow;
        if (held) ++held_slow;
      }
      if (w > 2.0 * kFloorRate_radps && held) ++held_fast;
    }
  }
  EXPECT_EQ(unknown, 0);
  // At rest the state is "resolved from rest", bar the first rest_time_s and the odd noisy sample above the
  // floor (about 0.7 % of rest samples: the measured |omega|^2 has a noise of 0.42 (rad/s)^2).
  EXPECT_LT(held_at_rest, 100);
  // The reference restarts from zero at every rest: it does not random-walk away over 100 s (integrated alpha
  // noise walks 0.35 rad/s^2 x 0.005 s x sqrt(200 Hz) = 0.025 rad/s per sqrt(s) per axis: 0.43 rad/s over 100
  // s in three axes, against about 0.02 over a rest_time_s of 0.25 s).
  std::printf("max |reference| at rest %.3g rad/s\n", max_ref_at_rest);
  EXPECT_LT(max_ref_at_rest, 0.1);
  EXPECT_GT(slow, 10);         // 0.5 x 1.02 rad/s each side of zero at 12.6 rad/s^2: 16 samples
  EXPECT_EQ(held_slow, slow);  // the flip through zero (0.16 s below the floor's rate) is held, not a rest
  EXPECT_EQ(held_fast, 0);
  // After the stop the array is at rest again within about rest_time_s: resolved, reference at zero.
  EXPECT_LT(last_held, stop_at + 100);
  EXPECT_EQ(d.sign_state(), AccelArraySign::kResolved);
  EXPECT_LT(d.omega_ref_radps().norm(), 0.05f);
}

// Switched on while turning: unknown (sign_known() false) until Reset() with the true rate, then resolved.
TEST(AccelArraySignStates, UnknownUntilReset) {
  const auto r = CubeArrayPositions<double>(0.1);
  AccelArrayDecoder<double, 4> d = CubeDecoder<double>();
  const Vec3d w(3.0, -4.0, 5.0);  // 405 deg/s, steady
  const auto f = AccelArrayForward<double, 4>(r, Vec3d(0, 0, -9.80665), Vec3d::Zero(), w);
  for (int k = 0; k < 50; ++k) {
    auto out = d.Decode(f, kDt_s);
    ASSERT_TRUE(out.ok());
    EXPECT_EQ(out->sign, AccelArraySign::kUnknown);
    EXPECT_FALSE(out->omega_resolved[0] || out->omega_resolved[1] || out->omega_resolved[2]);
    EXPECT_NEAR(std::fabs(out->omega_radps.dot(w)), w.squaredNorm(), 1e-9);  // right up to the sign
  }
  EXPECT_FALSE(d.sign_known());
  d.Reset(-w);  // a wrong seed is taken at its word: the sign follows it, flagged resolved
  auto out = d.Decode(f, kDt_s);
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->sign, AccelArraySign::kResolved);
  EXPECT_LT((out->omega_radps + w).norm(), 1e-9);
  d.Reset(w);
  EXPECT_EQ(d.sign_state(), AccelArraySign::kResolved);
  out = d.Decode(f, kDt_s);
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->sign, AccelArraySign::kResolved);
  EXPECT_TRUE(out->omega_resolved[0] && out->omega_resolved[1] && out->omega_resolved[2]);
  EXPECT_LT((out->omega_radps - w).norm(), 1e-9);
}

// rest_time_s = 0: every sample at or below the floor is a rest (the reference is zeroed on each); a pause of
// the same length as the default rest_time_s with rest_time_s = 1 s is held instead.
TEST(AccelArraySignStates, RestTimeParameter) {
  const auto r = CubeArrayPositions<double>(0.1);
  const auto rest = AccelArrayForward<double, 4>(r, Vec3d(0, 0, -9.80665), Vec3d::Zero(), Vec3d::Zero());
  const auto spin = AccelArrayForward<double, 4>(r, Vec3d(0, 0, -9.80665), Vec3d::Zero(), Vec3d(0, 0, 5.0));
  for (const double rest_time : {0.0, 1.0}) {
    AccelArrayDecoder<double, 4> d = CubeDecoder<double>(rest_time);
    d.Reset(Vec3d(0, 0, 5.0));
    ASSERT_TRUE(d.Decode(spin, kDt_s).ok());
    EXPECT_EQ(d.sign_state(), AccelArraySign::kResolved);
    // A step to zero rate (no alpha in the readings: the reference keeps its 5 rad/s while held).
    for (int k = 0; k < 60; ++k) ASSERT_TRUE(d.Decode(rest, kDt_s).ok());  // 0.3 s
    if (rest_time == 0.0) {
      EXPECT_EQ(d.sign_state(), AccelArraySign::kResolved);
      EXPECT_EQ(d.omega_ref_radps(), Vec3d::Zero());
    } else {
      EXPECT_EQ(d.sign_state(), AccelArraySign::kHeld);
      EXPECT_LT((d.omega_ref_radps() - Vec3d(0, 0, 5.0)).norm(), 1e-9);
    }
  }
}

}  // namespace
