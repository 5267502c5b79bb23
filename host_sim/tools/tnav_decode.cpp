// tnav decode: gyro-free accelerometer-array decoder over a CSV stream (math/accel_array.hpp), and the
// Monte-Carlo noise study behind docs/accel_array.md (--noise-study).
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "host_sim/host_io.hpp"
#include "host_sim/tools/args.hpp"
#include "host_sim/tools/array_description.hpp"
#include "host_sim/tools/csv_util.hpp"
#include "host_sim/tools/tnav_command.hpp"
#include "math/accel_array.hpp"
#include "math/array_filter.hpp"
#include "math/array_geometry.hpp"
#include "math/units.hpp"

namespace {

using tn::host::tools::csv::ParseNumber;
using tn::host::tools::csv::SplitCsv;

constexpr int kMaxSensors = 8;
using tn::math::kPi;
using tn::math::kStandardGravity_mps2;

void Usage(std::FILE* out) {
  std::fprintf(
      out,
      "usage: tnav decode --input FILE.csv [--cube-side-m S | --positions FILE.csv] [--output FILE.csv]\n"
      "                   [--float] [--omega-sq-floor X] [--rest-time S] [--reset-at T[,T...]] [--flags]\n"
      "       tnav decode --filter --input FILE.csv [--cube-side-m S | --positions FILE.csv] [--gyros]\n"
      "                   [--output FILE.csv] [--float] [--reset-at T[,T...]] [--accel-noise X] "
      "[--gyro-noise X]\n"
      "                   [--alpha-walk X] [--alpha-tau S] [--accel-walk X] [--accel-limit X] [--gyro-limit "
      "X]\n"
      "                   [--iterations K]\n"
      "       tnav decode --check [--cube-side-m S | --positions FILE.csv]\n"
      "       tnav decode --noise-study [--sigma-mg 5] [--cube-side-m 0.1] [--samples 20000] [--seed 1]\n"
      "\n"
      "Decodes N = 4..%d triaxial accelerometers (gyro-free IMU, Parsa, Angeles & Misra 2004) into the\n"
      "centroid specific force, angular acceleration and angular rate, body frame.\n"
      "\n"
      "  --input FILE.csv     header t_s,a1x_mps2,a1y_mps2,a1z_mps2,...,aNx_mps2,aNy_mps2,aNz_mps2\n"
      "                       (sensor readings in each sensor's own axes, m/s^2; t_s strictly increasing)\n"
      "  --cube-side-m S      sensors on alternate corners of a cube of side S (default 0.1):\n"
      "                       r1=(-s,-s,s) r2=(s,s,s) r3=(s,-s,-s) r4=(-s,s,-s), s=S/2 (N = 4 only)\n"
      "  --positions FILE     array description, one row per sensor: header x_m,y_m,z_m (array frame,\n"
      "                       any origin), optionally each sensor's rotation to the array frame as\n"
      "                       r11..r33 (C_array_from_sensor, row-major) or roll_deg,pitch_deg,yaw_deg,\n"
      "                       and has_gyro (docs/formats.md); without rotations the sensors are aligned\n"
      "  --check              print the geometry check (per-term noise gain, weak and unobservable terms)\n"
      "                       and exit: 0 observable, 1 refused\n"
      "  --output FILE        write here instead of stdout\n"
      "  --float              decode in single precision (as on the target); default double\n"
      "  --omega-sq-floor X   sign-resolution floor on omega_i*omega_j, (rad/s)^2 (default 1e-4; noise\n"
      "                       study: 3 sigma of the symmetric part, about 1.0 for 5 mg on 100 mm)\n"
      "  --rest-time S        the measured |omega|^2 must stay at or below the floor this long, s, for the\n"
      "                       array to count as at rest: the sign reference restarts from zero\n"
      "                       (default 0.25; 0: every sample below the floor)\n"
      "  --reset-at T[,T...]  the array is at rest at these times, s: the sign history is forgotten and\n"
      "                       restarted from omega = 0 before the first sample with t_s >= T\n"
      "  --flags              append columns resolvedx,resolvedy,resolvedz (0/1) and sign_state (0 unknown:\n"
      "                       the sign is a guess, 1 resolved: turning with the sign tracked, or at rest,\n"
      "                       2 held: below the floor mid-motion, the last resolved sign carried)\n"
      "\n"
      "Output header: t_s,acx_mps2,acy_mps2,acz_mps2,alphax_radps2,alphay_radps2,alphaz_radps2,\n"
      "omegax_radps,omegay_radps,omegaz_radps. The first sample assumes the array starts at rest\n"
      "(sign reference omega = 0); later signs follow the previous omega + alpha dt, and every rest\n"
      "restarts the reference from zero. Started while turning, the sign is a guess (sign_state 0) until\n"
      "the array comes to rest or a --reset-at time.\n"
      "\n"
      "--filter: the array filter (math/array_filter.hpp): an extended Kalman filter with omega, alpha and\n"
      "a_c as states, omega propagated by alpha, corrected by every reading through the full model; the "
      "sign\n"
      "comes from the dynamics (starts at rest). Same output columns. N = 2..%d sensors, any layout:\n"
      "  --gyros              the input also has gyro columns g1x_radps,g1y_radps,g1z_radps,...,gNz_radps\n"
      "                       (one triaxial gyro per position, body axes, after the accelerometer columns)\n"
      "                       and the filter fuses them\n"
      "  --accel-noise X      1 sigma of one accelerometer axis per sample, m/s^2 (default 0.049: 5 mg)\n"
      "  --gyro-noise X       1 sigma of one gyro axis per sample, rad/s (default 0.01)\n"
      "  --alpha-walk X       angular-jerk density driving alpha, rad/s^2 per sqrt(s) (default 100)\n"
      "  --alpha-tau S        Gauss-Markov time constant of alpha, s (default 0: random walk)\n"
      "  --accel-walk X       centroid specific-force random walk, m/s^2 per sqrt(s) (default 50)\n"
      "  --accel-limit X      skip a sensor for the sample when an axis reads |f| >= X, m/s^2 (saturation;\n"
      "                       default 0: no limit); --gyro-limit X the same for the gyros, rad/s\n"
      "  --iterations K       1 (default): one sensor at a time; K = 2..8: K Gauss-Newton iterations of\n"
      "                       the whole update (iterated EKF, all sensors relinearised at each)\n"
      "  --reset-at T         the filter restarts at rest (omega = alpha = 0) at these times\n"
      "\n"
      "--noise-study: white noise of sigma-mg per axis on every reading, steady rotation at a range of\n"
      "rates about z and about the body diagonal; prints a markdown table of sigma(alpha), sigma(omega)\n"
      "and the fraction of samples with a wrong overall sign (200 Hz stream started from the truth).\n"
      "\n"
      "Every decode runs the geometry check first: a layout that cannot observe a term the decoder needs\n"
      "(alpha about an axis without spread, a coplanar array's out-of-plane terms) is refused with exit 1.\n"
      "\nExit: 0 ok, 2 bad arguments, 1 bad data.\n",
      kMaxSensors, kMaxSensors);
}

int ArgError(const char* msg, const char* arg = "") {
  std::fprintf(stderr, "tnav decode: error: %s%s\n", msg, arg);
  return 2;
}
int DataError(const std::string& msg) {
  std::fprintf(stderr, "tnav decode: error: %s\n", msg.c_str());
  return 1;
}

struct Options {
  std::string input, output, positions;
  double cube_side_m = 0.1;
  bool cube_given = false;
  bool use_float = false;
  bool flags = false;
  bool check = false;
  double omega_sq_floor = -1.0;    // < 0: 1e-4 for decoding, 3 sigma of M's entries for the noise study
  double rest_time_s = -1.0;       // < 0: the decoder's default
  std::vector<double> reset_at_s;  // sorted ascending
  bool noise_study = false;
  bool filter = false;
  bool gyros = false;
  tn::math::ArrayFilterParams<double> filter_params;
  double sigma_mg = 5.0;
  long samples = 20000;
  unsigned seed = 1;
};

// The input stream: its header (checked) and the rows, read one at a time (memory does not grow with the
// file).
struct Input {
  std::FILE* f = nullptr;
  std::unique_ptr<tn::host::LineReader> lines;
  std::vector<std::string> head;
  int n = 0;
  ~Input() { tn::host::CloseInput(f); }
};

// min_sensors: 4 for the algebraic decoder (W from one sample needs a non-coplanar array), 2 for the filter.
int OpenInputCsv(const std::string& path, bool gyros, int min_sensors, Input* in) {
  std::string err;
  in->f = tn::host::OpenInput(path, err);
  if (in->f == nullptr) return DataError("input: " + err);
  in->lines = std::make_unique<tn::host::LineReader>(in->f);
  std::string line;
  const auto st = in->lines->Next(line);
  if (st == tn::host::LineReader::kError) return DataError("input '" + path + "': " + in->lines->error());
  if (st == tn::host::LineReader::kEnd) return DataError("input '" + path + "' is empty (expected a header)");
  const auto head = SplitCsv(line);
  if (head.empty() || head[0] != "t_s") return DataError("input header must start with t_s");
  const size_t per_sensor = gyros ? 6 : 3;
  if (head.size() < 1 + static_cast<size_t>(min_sensors) * per_sensor || (head.size() - 1) % per_sensor != 0)
    return DataError(std::string("input header needs t_s and ") +
                     (gyros ? "6 columns per sensor (3 accelerometer, 3 gyro)" : "3 columns per sensor") +
                     " for at least " + std::to_string(min_sensors) + " sensors (got " +
                     std::to_string(head.size()) + " columns)");
  const int n = static_cast<int>((head.size() - 1) / per_sensor);
  if (n > kMaxSensors) return DataError("at most " + std::to_string(kMaxSensors) + " sensors supported");
  for (int c = 1; c < static_cast<int>(head.size()); ++c) {
    const char ax[3] = {'x', 'y', 'z'};
    const int i = (c - 1) / 3 % n, k = (c - 1) % 3;
    const bool gyro = c > 3 * n;
    const std::string want = (gyro ? "g" : "a") + std::to_string(i + 1) + ax[k] + (gyro ? "_radps" : "_mps2");
    const std::string& got = head[static_cast<size_t>(c)];
    if (got != want)
      return DataError("input column " + std::to_string(c + 1) + " is '" + got + "', expected '" + want +
                       "'");
  }
  in->head = head;
  in->n = n;
  return 0;
}

// One data row into v (all columns finite decimals, t_s after the previous sample's). 0 or the exit code.
int ParseRow(const Input& in, const std::string& line, long row, long samples, double prev_t,
             std::vector<double>* v) {
  const auto cells = SplitCsv(line);
  if (cells.size() != in.head.size())
    return DataError("line " + std::to_string(row) + ": " + std::to_string(cells.size()) +
                     " columns, expected " + std::to_string(in.head.size()));
  for (size_t c = 0; c < cells.size(); ++c) {
    if (!ParseNumber(cells[c], &(*v)[c]))
      return DataError("line " + std::to_string(row) + ": column '" + in.head[c] +
                       "' is not a finite number (decimal only): '" + cells[c] + "'");
  }
  if (samples > 0 && !((*v)[0] > prev_t))
    return DataError("line " + std::to_string(row) + ": t_s is not strictly increasing");
  return 0;
}

constexpr const char* kOutHeader =
    "t_s,acx_mps2,acy_mps2,acz_mps2,alphax_radps2,alphay_radps2,alphaz_radps2,omegax_radps,omegay_radps,"
    "omegaz_radps";

// The row loop both decoders share: every data row parsed (ParseRow), dt from the previous row, the
// --reset-at times turned into a reset flag; step(v, dt, reset, row) decodes and writes one row (0, or the
// exit code). Memory does not grow with the file.
template <typename Step>
int ForEachRow(Input& in, const Options& opt, Step&& step) {
  std::string line;
  std::vector<double> v(in.head.size());
  double prev_t = 0.0;
  long samples = 0;
  std::size_t next_reset = 0;
  tn::host::LineReader::Status st;
  while ((st = in.lines->Next(line)) == tn::host::LineReader::kLine) {
    const long row = in.lines->line_no();
    if (line.empty()) continue;
    if (const int rc = ParseRow(in, line, row, samples, prev_t, &v)) return rc;
    const double dt = samples == 0 ? 0.0 : v[0] - prev_t;
    prev_t = v[0];
    ++samples;
    bool reset = false;
    while (next_reset < opt.reset_at_s.size() && opt.reset_at_s[next_reset] <= v[0]) {
      reset = true;
      ++next_reset;
    }
    if (const int rc = step(v, dt, reset, row, samples)) return rc;
  }
  if (st == tn::host::LineReader::kError) return DataError("input: " + in.lines->error());
  if (samples == 0) return DataError("input has a header but no samples");
  return 0;
}

int WriteError() { return DataError(std::string("write error: ") + std::strerror(errno ? errno : EIO)); }

// t_s and the nine decoded values (without the line end); false on a write error.
template <typename V>
bool WriteMotion(std::FILE* out, double t_s, const V& a, const V& al, const V& w) {
  return std::fprintf(out, "%.9g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g", t_s,
                      static_cast<double>(a.x()), static_cast<double>(a.y()), static_cast<double>(a.z()),
                      static_cast<double>(al.x()), static_cast<double>(al.y()), static_cast<double>(al.z()),
                      static_cast<double>(w.x()), static_cast<double>(w.y()), static_cast<double>(w.z())) > 0;
}

template <typename T, int N>
std::array<Eigen::Matrix<T, 3, 1>, N> Triads(const std::vector<double>& v, size_t first) {
  std::array<Eigen::Matrix<T, 3, 1>, N> f;
  for (size_t i = 0; i < static_cast<size_t>(N); ++i) {
    const size_t c = first + 3 * i;
    f[i] = Eigen::Vector3d(v[c], v[c + 1], v[c + 2]).cast<T>();
  }
  return f;
}

template <typename T, int N>
int DecodeStream(Input& in, const tn::host::tools::HostArrayDescription& desc, const Options& opt,
                 std::FILE* out) {
  using D = tn::math::AccelArrayDecoder<T, N>;
  typename D::Positions r;
  typename D::Rotations rot;
  for (size_t i = 0; i < static_cast<size_t>(N); ++i) {
    r[i] = desc.sensors[i].r_array_m.cast<T>();
    rot[i] = desc.sensors[i].C_array_from_sensor.cast<T>();
  }
  tn::math::AccelArrayParams<T> params;
  params.omega_sq_floor_radps2 = static_cast<T>(opt.omega_sq_floor < 0 ? 1e-4 : opt.omega_sq_floor);
  if (opt.rest_time_s >= 0) params.rest_time_s = static_cast<T>(opt.rest_time_s);
  auto dec = D::Create(r, desc.has_rotations ? &rot : nullptr, params);
  if (!dec.ok())
    return DataError(std::string("bad sensor positions: ") + tn::math::AccelArrayErrorText(dec.error()));
  if (std::fprintf(out, "%s%s\n", kOutHeader, opt.flags ? ",resolvedx,resolvedy,resolvedz,sign_state" : "") <
      0)
    return WriteError();
  return ForEachRow(
      in, opt, [&](const std::vector<double>& v, double dt, bool reset, long row, long samples) {
        if (reset) dec.value().Reset();
        auto m = dec.value().Decode(Triads<T, N>(v, 1), static_cast<T>(dt));
        if (!m.ok())
          return DataError("sample " + std::to_string(samples) + ": " +
                           tn::math::AccelArrayErrorText(m.error()));
        const auto& a = m->a_c_mps2;
        const auto& al = m->alpha_radps2;
        const auto& w = m->omega_radps;
        if (!tn::host::tools::csv::AllFinite(a.x(), a.y(), a.z(), al.x(), al.y(), al.z(), w.x(), w.y(),
                                             w.z()))
          return DataError("line " + std::to_string(row) +
                           ": the readings give a non-finite result (out of range)");
        bool ok = WriteMotion(out, v[0], a, al, w);
        if (ok && opt.flags)
          ok = std::fprintf(out, ",%d,%d,%d,%d", m->omega_resolved[0] ? 1 : 0, m->omega_resolved[1] ? 1 : 0,
                            m->omega_resolved[2] ? 1 : 0, static_cast<int>(m->sign)) > 0;
        return ok && std::fputc('\n', out) != EOF ? 0 : WriteError();
      });
}

// --filter: the array filter over the stream (same output columns as the algebraic decoder).
template <typename T, int N>
int FilterStream(Input& in, const tn::host::tools::HostArrayDescription& desc, const Options& opt,
                 std::FILE* out) {
  using F = tn::math::ArrayFilter<T, N>;
  typename F::Positions r;
  typename F::Rotations c;
  for (size_t i = 0; i < static_cast<size_t>(N); ++i) {
    const auto& sensor = desc.sensors[i];
    r[i] = sensor.r_array_m.cast<T>();
    c[i] = sensor.C_array_from_sensor.cast<T>();
    // The filter mounts the gyro at position i as its accelerometer (one rotation per position).
    if (opt.gyros && !sensor.C_array_from_gyro.isApprox(sensor.C_array_from_sensor, 1e-9))
      return DataError(
          "--filter --gyros: sensor " + std::to_string(i + 1) +
          "'s gyro is mounted unlike its accelerometer (the filter takes one rotation per position)");
  }
  const auto& pd = opt.filter_params;
  tn::math::ArrayFilterParams<T> params;
  params.accel_noise_mps2 = static_cast<T>(pd.accel_noise_mps2);
  params.gyro_noise_radps = static_cast<T>(pd.gyro_noise_radps);
  params.alpha_walk_radps2_per_rts = static_cast<T>(pd.alpha_walk_radps2_per_rts);
  params.alpha_time_constant_s = static_cast<T>(pd.alpha_time_constant_s);
  params.accel_walk_mps2_per_rts = static_cast<T>(pd.accel_walk_mps2_per_rts);
  params.accel_limit_mps2 = static_cast<T>(pd.accel_limit_mps2);
  params.gyro_limit_radps = static_cast<T>(pd.gyro_limit_radps);
  params.update_iterations = pd.update_iterations;
  auto filt = F::Create(r, &c, params);
  if (!filt.ok())
    return DataError(std::string("bad filter set-up: ") + tn::math::ArrayFilterErrorText(filt.error()));
  if (std::fprintf(out, "%s\n", kOutHeader) < 0) return WriteError();
  return ForEachRow(in, opt, [&](const std::vector<double>& v, double dt, bool reset, long, long samples) {
    if (reset) filt.value().Reset();
    const typename F::Readings g =
        opt.gyros ? Triads<T, N>(v, 1 + 3 * static_cast<size_t>(N)) : typename F::Readings{};
    auto m = filt.value().Update(Triads<T, N>(v, 1), opt.gyros ? &g : nullptr, static_cast<T>(dt));
    if (!m.ok())
      return DataError("sample " + std::to_string(samples) + ": " +
                       tn::math::ArrayFilterErrorText(m.error()));
    const bool ok = WriteMotion(out, v[0], m->a_c_mps2, m->alpha_radps2, m->omega_radps);
    return ok && std::fputc('\n', out) != EOF ? 0 : WriteError();
  });
}

// Calls stream(std::integral_constant<int, N>) for the input's sensor count N in [lo, kMaxSensors]: one
// instantiation per supported count.
template <int N, typename Stream>
int ForSensorCount(int n, int lo, Stream&& stream) {
  if constexpr (N > kMaxSensors) {
    (void)n;
    (void)lo;
    (void)stream;
    return DataError("unsupported number of sensors");
  } else {
    if (n == N && n >= lo) return stream(std::integral_constant<int, N>{});
    return ForSensorCount<N + 1>(n, lo, stream);
  }
}

template <typename T>
int FilterAnyN(Input& in, const tn::host::tools::HostArrayDescription& pos, const Options& opt,
               std::FILE* out) {
  return ForSensorCount<2>(in.n, 2,
                           [&](auto n) { return FilterStream<T, decltype(n)::value>(in, pos, opt, out); });
}

template <typename T>
int DecodeAnyN(Input& in, const tn::host::tools::HostArrayDescription& pos, const Options& opt,
               std::FILE* out) {
  return ForSensorCount<4>(in.n, 4,
                           [&](auto n) { return DecodeStream<T, decltype(n)::value>(in, pos, opt, out); });
}

// Monte Carlo: steady rotation (alpha = 0) at |omega| about a given axis, centroid at rest under gravity,
// sigma per axis on every reading; the decoder runs as a 200 Hz stream started from the true rate.
int NoiseStudy(const Options& opt) {
  using D = tn::math::AccelArrayDecoder<double, 4>;
  const auto r = tn::math::CubeArrayPositions<double>(opt.cube_side_m);
  auto dec = D::Create(r);
  if (!dec.ok()) return DataError(tn::math::AccelArrayErrorText(dec.error()));
  const double sigma = opt.sigma_mg * 1e-3 * kStandardGravity_mps2;
  // Default floor: 3 sigma of an entry of the symmetric part, 3 sigma sqrt(sum_i P_ik^2) / sqrt(2).
  tn::math::AccelArrayParams<double> params;
  params.omega_sq_floor_radps2 = opt.omega_sq_floor >= 0
                                     ? opt.omega_sq_floor
                                     : 3.0 * sigma * dec->P().colwise().norm().maxCoeff() / std::sqrt(2.0);
  params.prediction_floor_radps = 3.0 * sigma * dec->P().colwise().norm().maxCoeff() / std::sqrt(2.0) * 0.005;
  dec.value().set_params(params);
  std::mt19937_64 rng(opt.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double rates_dps[] = {0, 5, 10, 20, 30, 45, 60, 90, 120, 180, 360, 720};
  const Eigen::Vector3d axes[2] = {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 1, 1).normalized()};
  const char* axis_names[2] = {"z", "diagonal (1,1,1)"};
  std::printf(
      "noise study: cube side %.3g m, %.3g mg per axis (%.4g m/s^2), %ld samples per row at 200 Hz, "
      "floor %.3g (rad/s)^2\n\n",
      opt.cube_side_m, opt.sigma_mg, sigma, opt.samples, params.omega_sq_floor_radps2);
  std::printf(
      "| axis | \\|omega\\| deg/s | sigma(alpha) rad/s^2 (per axis) | sigma(omega) deg/s (per axis) | "
      "bias \\|omega\\| deg/s | wrong overall sign | any component flipped | unresolved | wrong while "
      "flagged "
      "resolved |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (int ax = 0; ax < 2; ++ax) {
    for (double rate_dps : rates_dps) {
      const Eigen::Vector3d w = axes[ax] * rate_dps * kPi / 180.0;
      const auto f0 = tn::math::AccelArrayForward<double, 4>(r, Eigen::Vector3d(0, 0, -kStandardGravity_mps2),
                                                             Eigen::Vector3d::Zero(), w);
      dec.value().Reset(w);
      double s_alpha = 0, s_omega = 0, mean_norm = 0;
      long wrong = 0, flipped = 0, unresolved = 0, wrong_resolved = 0;
      for (long k = 0; k < opt.samples; ++k) {
        std::array<Eigen::Vector3d, 4> f = f0;
        for (auto& v : f) v += sigma * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
        auto m = dec.value().Decode(f, 0.005);
        if (!m.ok()) return DataError("decode failed in noise study");
        s_alpha += m->alpha_radps2.squaredNorm();
        s_omega += (m->omega_radps - w).squaredNorm();
        mean_norm += m->omega_radps.norm();
        if (rate_dps > 0 && m->omega_radps.dot(w) < 0) ++wrong;
        bool any = false;
        for (int c = 0; c < 3; ++c)
          if (std::fabs(w(c)) > 1e-12 && (m->omega_radps(c) < 0) != (w(c) < 0)) any = true;
        if (any) ++flipped;
        const bool res = m->omega_resolved[0] || m->omega_resolved[1] || m->omega_resolved[2];
        if (!res) ++unresolved;
        for (int c = 0; c < 3; ++c)
          if (m->omega_resolved[static_cast<size_t>(c)] && (m->omega_radps(c) < 0) != (w(c) < 0)) {
            ++wrong_resolved;
            break;
          }
      }
      const double ns = static_cast<double>(opt.samples);
      std::printf("| %s | %g | %.3g | %.3g | %+.3g | %.3g%% | %.3g%% | %.3g%% | %.3g%% |\n", axis_names[ax],
                  rate_dps, std::sqrt(s_alpha / ns / 3.0), std::sqrt(s_omega / ns / 3.0) * 180.0 / kPi,
                  (mean_norm / ns - w.norm()) * 180.0 / kPi, 100.0 * static_cast<double>(wrong) / ns,
                  100.0 * static_cast<double>(flipped) / ns, 100.0 * static_cast<double>(unresolved) / ns,
                  100.0 * static_cast<double>(wrong_resolved) / ns);
    }
  }
  return 0;
}

// The array description: the --positions file, or the cube's four aligned sensors.
int LoadDescription(const Options& opt, tn::host::tools::HostArrayDescription* desc) {
  if (opt.positions.empty()) {
    std::vector<Eigen::Vector3d> pos;
    for (const auto& p : tn::math::CubeArrayPositions<double>(opt.cube_side_m)) pos.push_back(p);
    *desc = tn::host::tools::HostArrayDescription::FromPositions(pos);
    return 0;
  }
  const std::string perr = tn::host::tools::ReadArrayDescription(opt.positions, desc);
  if (!perr.empty()) return DataError(perr);
  if (desc->sensors.size() < 4 || desc->sensors.size() > static_cast<size_t>(kMaxSensors))
    return DataError("positions file has " + std::to_string(desc->sensors.size()) + " sensors (4.." +
                     std::to_string(kMaxSensors) + " supported)");
  return 0;
}

// The geometry check of a description, every term asked (the decoder needs all of W).
tn::math::ArrayGeometryReport GeometryOf(const tn::host::tools::HostArrayDescription& desc) {
  const std::vector<Eigen::Vector3d> r = desc.Positions();
  return tn::math::CheckArrayGeometry<double>(r.data(), static_cast<int>(r.size()));
}

// tnav decode --check: the geometry report on stdout; exit 1 when a term the decoder needs is unobservable.
int CheckGeometry(const Options& opt) {
  tn::host::tools::HostArrayDescription desc;
  if (int rc = LoadDescription(opt, &desc)) return rc;
  const tn::math::ArrayGeometryReport rep = GeometryOf(desc);
  std::fputs(tn::host::tools::GeometryTable(rep, static_cast<int>(desc.sensors.size())).c_str(), stdout);
  if (std::fflush(stdout) != 0) return DataError("write error on stdout");
  const std::string why = tn::host::tools::GeometryRefusal(rep);
  if (!why.empty()) return DataError(why);
  return 0;
}

// "T[,T...]": decimal seconds, any order (sorted here).
bool ParseTimes(const char* text, std::vector<double>* out, std::string& why) {
  for (const std::string& cell : SplitCsv(text)) {
    double t = 0;
    if (!ParseNumber(cell, &t)) {
      why = "'" + cell + "' is not a decimal number of seconds";
      return false;
    }
    out->push_back(t);
  }
  if (out->empty()) {
    why = "no times given";
    return false;
  }
  std::sort(out->begin(), out->end());
  return true;
}

// Parses the options and checks that they fit together. -1 to go on, else the exit status.
int ParseDecodeOptions(int argc, char** argv, Options* opt) {
  long long samples = opt->samples, seed = opt->seed, iterations = 1;
  tn::host::tools::args::Parser args("tnav decode");
  args.Text("--input", &opt->input)
      .Text("--output", &opt->output)
      .Text("--positions", &opt->positions)
      .Number("--cube-side-m", &opt->cube_side_m, 0.0, 1.0e3, &opt->cube_given, true)
      .Number("--omega-sq-floor", &opt->omega_sq_floor, 0.0, 1.0e12)
      .Number("--rest-time", &opt->rest_time_s, 0.0, 1.0e6)
      .Custom("--reset-at",
              [opt](const char* v, std::string& why) { return ParseTimes(v, &opt->reset_at_s, why); })
      .Number("--sigma-mg", &opt->sigma_mg, 0.0, 1.0e6)
      .Integer("--samples", &samples, 1, 100000000)
      .Integer("--seed", &seed, 0, 4294967295LL)
      .Flag("--float", &opt->use_float)
      .Flag("--flags", &opt->flags)
      .Flag("--noise-study", &opt->noise_study)
      .Flag("--filter", &opt->filter)
      .Flag("--gyros", &opt->gyros)
      .Number("--accel-noise", &opt->filter_params.accel_noise_mps2, 0.0, 1.0e6, nullptr, true)
      .Number("--gyro-noise", &opt->filter_params.gyro_noise_radps, 0.0, 1.0e6, nullptr, true)
      .Number("--alpha-walk", &opt->filter_params.alpha_walk_radps2_per_rts, 0.0, 1.0e9, nullptr, true)
      .Number("--alpha-tau", &opt->filter_params.alpha_time_constant_s, 0.0, 1.0e9)
      .Number("--accel-walk", &opt->filter_params.accel_walk_mps2_per_rts, 0.0, 1.0e9, nullptr, true)
      .Number("--accel-limit", &opt->filter_params.accel_limit_mps2, 0.0, 1.0e9)
      .Number("--gyro-limit", &opt->filter_params.gyro_limit_radps, 0.0, 1.0e9)
      .Integer("--iterations", &iterations, 1, 8)
      .Flag("--check", &opt->check);
  if (const int rc = args.Run(argc, argv, 1, Usage); rc >= 0) return rc;
  opt->samples = static_cast<long>(samples);
  opt->filter_params.update_iterations = static_cast<int>(iterations);
  opt->seed = static_cast<unsigned>(seed);
  const char* filter_only[] = {"--gyros",      "--accel-noise", "--gyro-noise", "--alpha-walk", "--alpha-tau",
                               "--accel-walk", "--accel-limit", "--gyro-limit", "--iterations"};
  for (const char* name : filter_only) {
    if (!opt->filter && args.Seen(name)) return ArgError(name, " applies to --filter only");
  }
  if (opt->filter &&
      (opt->noise_study || opt->flags || args.Seen("--omega-sq-floor") || args.Seen("--rest-time")))
    return ArgError(
        "--noise-study, --flags, --omega-sq-floor and --rest-time apply to the algebraic decoder, "
        "not to --filter");
  if (opt->noise_study && (args.Seen("--reset-at") || args.Seen("--rest-time")))
    return ArgError("--reset-at and --rest-time apply to decoding, not to --noise-study");
  return -1;
}

// Decodes (or filters) the input file with the array description into the output.
int DecodeFile(const Options& opt) {
  std::string err;
  if (!tn::host::CheckOutputsAreNotInputs({opt.input, opt.positions}, {opt.output}, err))
    return ArgError(err.c_str());
  Input in;
  if (int rc = OpenInputCsv(opt.input, opt.gyros, opt.filter ? 2 : 4, &in)) return rc;
  tn::host::tools::HostArrayDescription pos;
  if (int rc = LoadDescription(opt, &pos)) return rc;
  if (static_cast<int>(pos.sensors.size()) != in.n) {
    if (opt.positions.empty())
      return DataError("--cube-side-m describes 4 sensors; input has " + std::to_string(in.n) +
                       " (use --positions)");
    return DataError("positions file has " + std::to_string(pos.sensors.size()) + " sensors, input has " +
                     std::to_string(in.n));
  }
  if (const std::string why = tn::host::tools::GeometryRefusal(GeometryOf(pos)); !why.empty())
    return DataError(why);
  tn::host::OutputFile out;
  if (!out.Open(opt.output.empty() ? "-" : opt.output, err)) return DataError(err);
  int rc = 0;
  if (opt.filter) {
    rc = opt.use_float ? FilterAnyN<float>(in, pos, opt, out.get())
                       : FilterAnyN<double>(in, pos, opt, out.get());
  } else {
    rc = opt.use_float ? DecodeAnyN<float>(in, pos, opt, out.get())
                       : DecodeAnyN<double>(in, pos, opt, out.get());
  }
  if (rc != 0) return rc;  // the output file (if any) is not written: OutputFile drops it
  if (!out.Commit(err)) return DataError(err);
  return 0;
}

int RunDecode(int argc, char** argv) {
  Options opt;
  if (const int rc = ParseDecodeOptions(argc, argv, &opt); rc >= 0) return rc;
  if (opt.noise_study) return NoiseStudy(opt);
  if (opt.cube_given && !opt.positions.empty())
    return ArgError("give either --cube-side-m or --positions, not both");
  if (opt.check) {
    if (!opt.input.empty() || !opt.output.empty())
      return ArgError(
          "--check reads only the array description (--positions or --cube-side-m), not --input/--output");
    return CheckGeometry(opt);
  }
  if (opt.input.empty()) return ArgError("--input FILE.csv is required (see --help)");
  return DecodeFile(opt);
}

}  // namespace

TNAV_COMMAND(decode, "gyro-free accelerometer array: a_c, alpha, omega from N accelerometers", RunDecode);
