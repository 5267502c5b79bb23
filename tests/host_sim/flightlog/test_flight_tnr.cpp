// `tnav log import FLIGHT --tnr OUT.tnr`: the flight re-encoded as the unit's recording. Every value in the
// recording is decoded back with the unit's own drivers (the code nearest to it, through the driver's
// conversion function, gives exactly the recorded value) and compared with the logged value it came from
// (within half a quantisation step); the GPS sentences go through the unit's NMEA parser; a value beyond a
// sensor's range is clipped at its rail and counted; a bad IMU choice is refused; the replay runs to the end.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "drivers/h48c/h48c.hpp"
#include "drivers/hmc5883l/hmc5883l.hpp"
#include "drivers/lisy300al/lisy300al.hpp"
#include "drivers/mpxv7002dp/mpxv7002dp.hpp"
#include "drivers/nmea/nmea.hpp"
#include "drivers/scp1000/scp1000.hpp"
#include "host_sim/flightlog/flight_log.hpp"
#include "host_sim/recording_io.hpp"
#include "math/units.hpp"
#include "tests/host_sim/tool_run.hpp"

namespace {

namespace rec = tn::drivers::recording;
const std::string kTnav = TETRANAV_BIN_DIR "/tnav";
const std::string kSim = TETRANAV_BIN_DIR "/tetranav-sim";
const std::string kExcerpt = TETRANAV_TEST_DATA_DIR "/flight/log171_head.bin";
const std::string kShared = TETRANAV_SOURCE_DIR "/../shared/data/flight/log171/log171.bin";

bool Exists(const std::string& p) { return static_cast<bool>(std::ifstream(p)); }

// The logged records of one instance, as the flight-log reader hands them over (the reader is checked against
// an independent Python reader in test_flight_log_dataflash.cpp).
struct Logged : tn::flightlog::FlightLogSink {
  std::vector<tn::flightlog::ImuRecord> imu;
  std::vector<tn::flightlog::MagRecord> mag;
  std::vector<tn::flightlog::BaroRecord> baro;
  std::vector<tn::flightlog::GpsRecord> gps;
  void OnImu(const tn::flightlog::ImuRecord& r) override {
    if (r.instance == 0 && r.has_rate) imu.push_back(r);
  }
  void OnMag(const tn::flightlog::MagRecord& r) override {
    if (r.instance == 0) mag.push_back(r);
  }
  void OnBaro(const tn::flightlog::BaroRecord& r) override {
    if (r.instance == 0) baro.push_back(r);
  }
  void OnGps(const tn::flightlog::GpsRecord& r) override {
    if (r.instance == 0 && r.fix_type >= 3) gps.push_back(r);
  }
};

Logged ReadLogged(const std::string& path) {
  Logged l;
  tn::flightlog::ReadReport rep;
  EXPECT_TRUE(tn::flightlog::ReadFlightLog(path, l, rep)) << rep.first_error;
  return l;
}

tn::host::Recording Import(const std::string& flight, const std::string& name,
                           const std::string& extra = "") {
  const std::string out = tn::test::TempPath(name);
  const tn::test::ToolResult r =
      tn::test::RunCommand(kTnav + " log import '" + flight + "' --tnr '" + out + "'" + extra);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  tn::host::Recording rec_out;
  std::string err;
  EXPECT_TRUE(tn::host::ReadRecordingFile(out, rec_out, err)) << err;
  return rec_out;
}

// Datasheet steps: H48C 3.3 V / 4095 / 0.3663 V/g; LISY300 3.3 V / 1024 / 3.3 mV/(deg/s); HMC5883L gain 1
// 1090 LSB/G; SCP1000 0.25 Pa.
const double kH48cStep_mps2 = 3.3 / 4095.0 / 0.3663 * 9.80665;
const double kLisyStep_radps = 3.3 / 1024.0 / 0.0033 * tn::math::kPi / 180.0;
const double kHmcStep_nt = 1e5 / 1090.0;

// Code nearest to an H48C value, decoded by the driver: must give the value back exactly.
void ExpectH48cCode(float v) {
  const tn::drivers::H48cParams p;
  const long code = std::lround(2048.0 + v / kH48cStep_mps2);
  ASSERT_EQ(tn::drivers::H48cAccelMps2(static_cast<std::uint16_t>(code), 2048, p), v);
}
void ExpectLisyCode(float v) {
  const tn::drivers::Lisy300Params p;
  const long code = std::lround(512.0 + v / kLisyStep_radps);
  ASSERT_EQ(tn::drivers::Lisy300RateRadps(static_cast<std::uint16_t>(code), p), v);
}

// The logged rate and specific force linearly interpolated at log time t (the documented resampling).
void Interp(const std::vector<tn::flightlog::ImuRecord>& imu, double t, double w[3], double f[3]) {
  std::size_t k = 1;
  while (k + 1 < imu.size() && imu[k].t_s < t) ++k;
  const auto& a = imu[k - 1];
  const auto& b = imu[k];
  const double u = (t - a.t_s) / (b.t_s - a.t_s);
  for (int i = 0; i < 3; ++i) {
    w[i] = a.gyro_body_radps[i] + u * (b.gyro_body_radps[i] - a.gyro_body_radps[i]);
    f[i] = a.accel_body_mps2[i] + u * (b.accel_body_mps2[i] - a.accel_body_mps2[i]);
  }
}

// True when log time t falls strictly inside an interval of more than 0.05 s between logged IMU samples (the
// encoder leaves such a gap empty, as a dropout).
bool InGap(const std::vector<tn::flightlog::ImuRecord>& imu, double t) {
  for (std::size_t k = 1; k < imu.size(); ++k) {
    if (imu[k].t_s - imu[k - 1].t_s > 0.05 && t > imu[k - 1].t_s && t < imu[k].t_s - 1e-9) return true;
  }
  return false;
}

// GIVEN the 16 s excerpt of the shared ArduCopter log WHEN it is re-encoded THEN every recorded IMU value
// sits on its sensor's code grid and within half a step of the logged value interpolated to its 200 Hz
// instant; the mean of the four array accelerometers is the specific force (the lever-arm terms cancel over a
// tetrahedron centred on the body origin); the magnetometer and barometer values decode to the logged ones.
TEST(FlightTnr, ExcerptDecodesThroughTheDrivers) {
  const Logged log = ReadLogged(kExcerpt);
  ASSERT_GT(log.imu.size(), 700u);
  const tn::host::Recording r = Import(kExcerpt, "head.tnr");
  EXPECT_EQ(r.header.accel_rate_hz, 200);
  EXPECT_EQ(r.header.array_sensor_count, 4);
  const double t0 = log.imu.front().t_s;
  std::size_t n_array = 0, n_gyro = 0, n_triad = 0, n_mag = 0, n_air = 0, mag_i = 0, baro_i = 0;
  std::uint64_t last_t_us = 0;
  for (const rec::Frame& f : r.frames) {
    const double t = t0 + static_cast<double>(f.t_us) * 1e-6;
    double w[3], sf[3];
    switch (f.type) {
      case rec::FrameType::kAccelArray:
        EXPECT_EQ(f.t_us % 5000, 0u);
        EXPECT_TRUE(n_array == 0 || f.t_us > last_t_us) << f.t_us;
        EXPECT_FALSE(InGap(log.imu, t)) << t;
        last_t_us = f.t_us;
        Interp(log.imu, t, w, sf);
        for (int k = 0; k < 3; ++k) {
          double mean = 0;
          for (int i = 0; i < 4; ++i) {
            ExpectH48cCode(f.values[3 * i + k]);
            mean += 0.25 * f.values[3 * i + k];
          }
          // Four roundings of half a step each, and the float interpolation.
          ASSERT_NEAR(mean, sf[k], 0.5 * kH48cStep_mps2 + 1e-4) << "t " << t << " axis " << k;
        }
        ++n_array;
        break;
      case rec::FrameType::kGyro:
      case rec::FrameType::kAccelTriad: {
        // Each axis on its sensor's code grid and within half a step of the interpolated logged value.
        const bool gyro = f.type == rec::FrameType::kGyro;
        Interp(log.imu, t, w, sf);
        for (int k = 0; k < 3; ++k) {
          gyro ? ExpectLisyCode(f.values[k]) : ExpectH48cCode(f.values[k]);
          ASSERT_NEAR(f.values[k], gyro ? w[k] : sf[k],
                      gyro ? 0.5 * kLisyStep_radps + 1e-6 : 0.5 * kH48cStep_mps2 + 1e-5)
              << "t " << t;
        }
        ++(gyro ? n_gyro : n_triad);
        break;
      }
      case rec::FrameType::kMag: {
        // The k-th frame is the k-th record, stamped at the first 20 ms magnetometer-task release after it
        // (and after the sets already written: at most one logged IMU interval, 20-25 ms, on).
        ASSERT_LT(mag_i, log.mag.size());
        EXPECT_GE(static_cast<double>(f.t_us) * 1e-6 + 1e-6, log.mag[mag_i].t_s - t0);
        EXPECT_LT(static_cast<double>(f.t_us) * 1e-6, log.mag[mag_i].t_s - t0 + 0.020 + 0.025);
        for (int k = 0; k < 3; ++k) {
          const long counts = std::lround(f.values[k] / kHmcStep_nt);
          ASSERT_EQ(tn::drivers::Hmc5883lFieldNt(static_cast<std::int16_t>(counts), 1), f.values[k]);
          ASSERT_NEAR(f.values[k], log.mag[mag_i].field_body_ut[k] * 1000.0, 0.5 * kHmcStep_nt + 1e-3);
        }
        ++mag_i;
        ++n_mag;
        break;
      }
      case rec::FrameType::kAir: {
        ASSERT_LT(baro_i, log.baro.size());
        EXPECT_GE(static_cast<double>(f.t_us) * 1e-6 + 1e-6, log.baro[baro_i].t_s - t0);
        EXPECT_LT(static_cast<double>(f.t_us) * 1e-6, log.baro[baro_i].t_s - t0 + 0.040 + 0.025);
        const long raw = std::lround(f.values[0] / 0.25);
        ASSERT_EQ(tn::drivers::Scp1000PressurePa(static_cast<std::uint8_t>(raw >> 16),
                                                 static_cast<std::uint16_t>(raw & 0xFFFF)),
                  f.values[0]);
        ASSERT_NEAR(f.values[0], log.baro[baro_i].pressure_pa, 0.125 + 0.01);
        ASSERT_NEAR(f.values[2], log.baro[baro_i].temperature_c, 0.025 + 1e-4);
        // No airspeed sensor on the quad: the MPXV7002DP reads zero within half its step (1000 Pa / 0.2 / the
        // supply code 3103 = 5 V x 0.5 / 3.3 V x 4096).
        EXPECT_LE(std::fabs(f.values[1]), 0.5 * 1000.0 / 0.2 / 3103.0 + 1e-4);
        ++baro_i;
        ++n_air;
        break;
      }
      default:
        break;
    }
  }
  // 14.9 s of IMU at 200 Hz; the magnetometer and barometer records at their logged rate (146 each).
  EXPECT_EQ(n_array, n_gyro);
  EXPECT_EQ(n_array, n_triad);
  // Every 5 ms instant from the first to the last logged sample, but those inside a logged gap (> 0.05 s).
  std::size_t want = 0;
  for (long k = 0; t0 + static_cast<double>(k) / 200.0 <= log.imu.back().t_s; ++k) {
    want += !InGap(log.imu, t0 + static_cast<double>(k) / 200.0);
  }
  EXPECT_GT(want, 2900u);
  EXPECT_EQ(n_array, want);
  EXPECT_EQ(n_mag, log.mag.size());
  EXPECT_EQ(n_air, log.baro.size());
}

// GIVEN a text log whose rates and specific force go beyond the LISY300 (300 deg/s) and H48C (about 2.95 g)
// ranges for 1 s WHEN it is re-encoded THEN the values there sit on the sensors' rails, and the count of
// clipped values the tool reports is the number of values at a rail.
TEST(FlightTnr, ClippingIsCountedAndReported) {
  std::string log =
      "FMT, 128, 89, FMT, BBnNZ, Type,Length,Name,Format,Columns\n"
      "FMT, 129, 31, IMU, Iffffff, TimeMS,GyrX,GyrY,GyrZ,AccX,AccY,AccZ\n";
  for (int k = 0; k <= 150; ++k) {
    const bool over = k >= 50 && k < 100;  // 1 s beyond range
    char line[160];
    std::snprintf(line, sizeof line, "IMU, %d, %.3f, 0.0, 0.1, 0.0, 0.0, %.3f\n", 1000 + 20 * k,
                  over ? 8.0 : 0.2, over ? -40.0 : -9.8);
    log += line;
  }
  const std::string path = tn::test::TempPath("clip.log");
  std::ofstream(path) << log;
  const std::string out = tn::test::TempPath("clip.tnr");
  const tn::test::ToolResult r =
      tn::test::RunCommand(kTnav + " log import '" + path + "' --tnr '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  tn::host::Recording rec_out;
  std::string err;
  ASSERT_TRUE(tn::host::ReadRecordingFile(out, rec_out, err)) << err;
  // Rails: LISY300 512 +- 307 codes (floor(300 deg/s x 1.024 codes/(deg/s))); H48C 2048 +- 1330 codes.
  const tn::drivers::Lisy300Params lp;
  const tn::drivers::H48cParams hp;
  const float gyro_rail = tn::drivers::Lisy300RateRadps(512 + 307, lp);
  const float accel_rail = tn::drivers::H48cAccelMps2(2048 - 1330, 2048, hp);
  long gyro_at_rail = 0, accel_at_rail = 0, gyro_over_span = 0;
  for (const rec::Frame& f : rec_out.frames) {
    const double t = static_cast<double>(f.t_us) * 1e-6;  // log time - 1.0 s
    if (f.type == rec::FrameType::kGyro) {
      gyro_at_rail += f.values[0] == gyro_rail;
      if (t >= 1.0 && t < 1.98) {
        ++gyro_over_span;
        EXPECT_EQ(f.values[0], gyro_rail) << t;
      }
    } else if (f.type == rec::FrameType::kAccelTriad || f.type == rec::FrameType::kAccelArray) {
      for (int k = 0; k < f.value_count; ++k) accel_at_rail += f.values[k] == accel_rail;
    }
  }
  EXPECT_GE(gyro_over_span, 190);
  char want[96];
  std::snprintf(want, sizeof want, "LISY300 %ld/", gyro_at_rail);
  EXPECT_NE(r.err.find(want), std::string::npos) << r.err;
  std::snprintf(want, sizeof want, "H48C %ld/", accel_at_rail);
  EXPECT_NE(r.err.find(want), std::string::npos) << r.err;
  EXPECT_GT(accel_at_rail, 5 * 190);
}

// The excerpt's recording replays through tetranav-sim to its last 200 Hz set (it ends before the first GPS
// fix).
TEST(FlightTnr, ExcerptReplaysToTheEnd) {
  const Logged log = ReadLogged(kExcerpt);
  (void)Import(kExcerpt, "head_replay.tnr");
  const tn::test::ToolResult sim =
      tn::test::RunShell(kSim + " --replay '" + tn::test::TempPath("head_replay.tnr") + "' --out '" +
                         tn::test::TempPath("head.csv") + "' </dev/null");
  ASSERT_EQ(sim.exit_code, 0) << sim.out;
  const std::size_t at = sim.out.find("where it was: t_s=");
  ASSERT_NE(at, std::string::npos) << sim.out;
  // The last set is the last 5 ms instant not after the last logged IMU record.
  const double span_s = log.imu.back().t_s - log.imu.front().t_s;
  EXPECT_NEAR(std::stod(sim.out.substr(at + 18)), std::floor(span_s * 200.0) / 200.0, 1e-3);
}

// A bad IMU choice and a log without IMU records are refused with one clear line (exit 1, nothing written).
TEST(FlightTnr, BadOrAbsentImuIsRefused) {
  const std::string out = tn::test::TempPath("bad.tnr");
  tn::test::ToolResult r =
      tn::test::RunCommand(kTnav + " log import '" + kExcerpt + "' --tnr '" + out + "' --imu 5");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "tnav log: error: --imu 5: the log has IMU instances 0 1 2\n");
  EXPECT_FALSE(Exists(out));
  const std::string no_imu = tn::test::TempPath("no_imu.log");
  std::ofstream(no_imu) << "FMT, 128, 89, FMT, BBnNZ, Type,Length,Name,Format,Columns\n"
                           "FMT, 130, 19, MAG, Ihhh, TimeMS,MagX,MagY,MagZ\nMAG, 1000, 100, 20, 400\n";
  r = tn::test::RunCommand(kTnav + " log import '" + no_imu + "' --tnr '" + out + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("holds no IMU records"), std::string::npos) << r.err;
  EXPECT_FALSE(Exists(out));
  r = tn::test::RunCommand(kTnav + " log import '" + kExcerpt + "' out_dir --tnr '" + out + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

// GIVEN the whole shared ArduCopter flight (243 s) WHEN it is re-encoded and replayed through tetranav-sim
// THEN the replay runs to the last 200 Hz set, every GPS sentence parses with the unit's NMEA parser to the
// logged fix, and the unit navigates: aligned, the GPS fixes used.
TEST(FlightTnr, WholeFlightReplaysToTheEnd) {
  if (!Exists(kShared)) GTEST_SKIP() << "no " << kShared << " (needs ../shared)";
  const Logged log = ReadLogged(kShared);
  const tn::host::Recording r = Import(kShared, "log171.tnr");
  std::size_t gi = 0, gga = 0;
  const double t0 = log.imu.front().t_s;
  for (const rec::Frame& f : r.frames) {
    if (f.type != rec::FrameType::kGpsNmea) continue;
    tn::drivers::nmea::Sentence s;
    ASSERT_EQ(tn::drivers::nmea::ParseSentence(f.text, f.text_len, s), tn::drivers::nmea::ParseError::kOk)
        << std::string(f.text, f.text_len);
    if (s.type != tn::drivers::nmea::SentenceType::kGga) continue;
    ASSERT_LT(gi, log.gps.size());
    EXPECT_GE(static_cast<double>(f.t_us) * 1e-6 + 1e-6, log.gps[gi].t_s - t0);
    // The GPS task's next 50 ms release after the sets already written: ArduPilot writes a GPS message
    // 0.1-0.15 s after its own time field, behind the IMU samples of that time.
    EXPECT_LT(static_cast<double>(f.t_us) * 1e-6, log.gps[gi].t_s - t0 + 0.25);
    // 1e-5 minute of arc (the sentence's last digit): 1.9 mm; half of it.
    EXPECT_NEAR(s.gga.lat_deg, log.gps[gi].lat_deg, 0.5e-5 / 60 + 1e-9);
    EXPECT_NEAR(s.gga.lon_deg, log.gps[gi].lon_deg, 0.5e-5 / 60 + 1e-9);
    EXPECT_NEAR(s.gga.alt_msl_m, log.gps[gi].alt_msl_m, 0.05 + 1e-3);
    ++gi;
    ++gga;
  }
  // Every fix in order (matched one by one above) but the last: logged after the last IMU sample, it lies
  // beyond the recording's last set, where the recording ends.
  EXPECT_EQ(gga + 1, log.gps.size());
  const std::string csv = tn::test::TempPath("log171_host.csv");
  const tn::test::ToolResult sim = tn::test::RunShell(
      kSim + " --replay '" + tn::test::TempPath("log171.tnr") + "' --out '" + csv + "' </dev/null");
  ASSERT_EQ(sim.exit_code, 0);
  const std::size_t at = sim.out.find("where it was: t_s=");
  ASSERT_NE(at, std::string::npos) << sim.out;
  const double t_end = std::stod(sim.out.substr(at + 18));
  EXPECT_NEAR(t_end, (log.imu.back().t_s - t0), 0.01);
  EXPECT_NE(sim.out.find("aligned=1"), std::string::npos) << sim.out;
  const std::size_t used = sim.out.find("gnss_pos_used=");
  ASSERT_NE(used, std::string::npos);
  EXPECT_GT(std::stol(sim.out.substr(used + 14)), 900);
}

}  // namespace
