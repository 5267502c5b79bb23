// The PX4 ULog reader (host_sim/flightlog/ulog_reader.hpp) against a second, independent reader
// (tests/host_sim/flightlog/ulog_reference.py, written from PX4's format description with Python's struct
// module): every topic's message count and first/last timestamps, every field of the mapped topics at three
// rows, the parameters, the info values and the appended data, on the shared PX4 logs
// (../shared/data/flight/ulog, skipped without them) and on an excerpt of sample_log_small.ulg in
// tests/data/flight (BSD-3-Clause, pyulog). Unit conversions are checked against their definitions (1 G = 100
// uT, 1e-7 deg, mm), the onboard attitude's Euler angles against the closed form of the 3-2-1 sequence.
// Damaged input (cut at many offsets, a broken definition, an undefined nested type, an unknown msg_id, a
// short data message, a damaged header, random bytes) never crashes, names the byte offset and decodes what
// can be read.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "host_sim/flightlog/ulog_reader.hpp"
#include "tests/host_sim/tool_run.hpp"

namespace {

namespace fl = tn::flightlog;
using tn::test::ReadWholeFile;
using tn::test::RunCommand;

const std::string kShared = std::string(TETRANAV_SOURCE_DIR) + "/../shared/data/flight/ulog/";
const std::string kExcerpt = std::string(TETRANAV_TEST_DATA_DIR) + "/flight/ulog_excerpt.ulg";

bool Exists(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f) std::fclose(f);
  return f != nullptr;
}

struct Count {
  std::uint64_t n = 0;
  double first_s = 0, last_s = 0;
};

// Keeps everything the reader hands out, per source topic and instance, in order.
class Collect : public fl::FlightLogSink {
 public:
  using Key = std::pair<std::string, int>;
  std::map<Key, Count> counts;
  std::map<Key, std::vector<fl::ImuRecord>> imu;
  std::map<Key, std::vector<fl::GpsRecord>> gps;
  std::map<Key, std::vector<fl::MagRecord>> mag;
  std::map<Key, std::vector<fl::BaroRecord>> baro;
  std::map<Key, std::vector<fl::AirspeedRecord>> air;
  std::map<Key, std::vector<fl::OnboardRecord>> onboard;
  std::map<std::string, double> params;
  std::vector<std::pair<std::string, std::string>> infos;
  std::uint64_t data = 0;

  void OnImu(const fl::ImuRecord& r) override { imu[{r.source, r.instance}].push_back(r); }
  void OnGps(const fl::GpsRecord& r) override { gps[{r.source, r.instance}].push_back(r); }
  void OnMag(const fl::MagRecord& r) override { mag[{r.source, r.instance}].push_back(r); }
  void OnBaro(const fl::BaroRecord& r) override { baro[{r.source, r.instance}].push_back(r); }
  void OnAirspeed(const fl::AirspeedRecord& r) override { air[{r.source, r.instance}].push_back(r); }
  void OnOnboard(const fl::OnboardRecord& r) override { onboard[{r.source, r.instance}].push_back(r); }
  void OnParam(double, const std::string& name, double value) override { params[name] = value; }
  void OnInfo(const std::string& key, const std::string& value) override { infos.emplace_back(key, value); }
  void OnMessage(const std::string& type, int instance, double t_s) override {
    Count& c = counts[{type, instance}];
    if (c.n++ == 0) c.first_s = t_s;
    c.last_s = t_s;
    ++data;
  }
  std::string LastInfo(const std::string& key) const {
    std::string v = "(none)";
    for (const auto& kv : infos) {
      if (kv.first == key) v = kv.second;
    }
    return v;
  }
};

struct Read {
  Collect sink;
  fl::ReadReport report;
  bool ok = false;
};

Read ReadBytes(const std::string& bytes) {
  Read r;
  // fmemopen of an empty buffer fails on some C libraries: give it one byte and a size of 0 to read.
  std::string copy = bytes.empty() ? std::string(1, '\0') : bytes;
  std::FILE* f = ::fmemopen(&copy[0], bytes.size(), "rb");
  if (f == nullptr) {
    ADD_FAILURE() << "fmemopen failed";
    return r;
  }
  r.ok = fl::ReadULog(f, r.sink, r.report);
  std::fclose(f);
  return r;
}

// What the independent reader prints (see its header).
struct Reference {
  int version = -1;
  std::vector<std::uint64_t> appended;
  struct TopicCount {
    std::uint64_t n;
    double first_us, last_us;
  };
  std::map<std::pair<std::string, int>, TopicCount> counts;
  // (topic, multi_id) -> row index -> field -> value
  std::map<std::pair<std::string, int>, std::map<std::size_t, std::map<std::string, double>>> values;
  std::map<std::pair<std::string, int>, std::map<std::string, std::uint64_t>> valid;
  std::map<std::string, double> params;
  std::map<std::string, std::string> infos;
  std::vector<std::pair<std::string, std::size_t>> info_multi;
  std::uint64_t dropouts = 0, dropout_ms = 0, data = 0;
};

Reference RunReference(const std::string& path) {
  Reference ref;
  const auto res = RunCommand("python3 '" + std::string(TETRANAV_SOURCE_DIR) +
                              "/tests/host_sim/flightlog/ulog_reference.py' '" + path + "'");
  EXPECT_EQ(res.exit_code, 0) << res.err;
  std::istringstream in(res.out);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "header") {
      ls >> ref.version;
    } else if (tag == "appended") {
      std::uint64_t o;
      while (ls >> o) ref.appended.push_back(o);
    } else if (tag == "count") {
      std::string topic;
      int multi;
      Reference::TopicCount c{};
      ls >> topic >> multi >> c.n >> c.first_us >> c.last_us;
      ref.counts[{topic, multi}] = c;
    } else if (tag == "value") {
      std::string topic, field, v;
      int multi;
      std::size_t row;
      ls >> topic >> multi >> row >> field >> v;
      ref.values[{topic, multi}][row][field] = std::strtod(v.c_str(), nullptr);
    } else if (tag == "valid") {
      std::string topic, field;
      int multi;
      std::uint64_t n;
      ls >> topic >> multi >> field >> n;
      ref.valid[{topic, multi}][field] = n;
    } else if (tag == "param") {
      std::string name, v;
      ls >> name >> v;
      ref.params[name] = std::strtod(v.c_str(), nullptr);
    } else if (tag == "info") {
      std::string key, rest;
      ls >> key;
      std::getline(ls, rest);
      ref.infos[key] = rest.empty() ? rest : rest.substr(1);
    } else if (tag == "infomulti") {
      std::string key;
      std::size_t len;
      ls >> key >> len;
      ref.info_multi.emplace_back(key, len);
    } else if (tag == "dropouts") {
      ls >> ref.dropouts >> ref.dropout_ms;
    } else if (tag == "data") {
      ls >> ref.data;
    }
  }
  return ref;
}

double V(const std::map<std::string, double>& row, const std::string& field) {
  const auto it = row.find(field);
  EXPECT_NE(it, row.end()) << "no field " << field;
  return it == row.end() ? NAN : it->second;
}

// The record time: timestamp_sample where the topic has it, else timestamp (microseconds in the log).
double SampleTimeS(const std::map<std::string, double>& row) {
  const auto it = row.find("timestamp_sample");
  return (it != row.end() && it->second > 0 ? it->second : V(row, "timestamp")) * 1e-6;
}

// An integration interval as logged: float seconds (older versions, always < 1 s) or integer microseconds.
double IntervalS(double logged) { return logged < 1.0 ? logged : logged * 1e-6; }

// 3-2-1 Euler angles of a unit quaternion (w, x, y, z), q_ned_from_body, in closed form.
void EulerClosedForm(double w, double x, double y, double z, double* roll, double* pitch, double* yaw) {
  *roll = std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
  *pitch = std::asin(2 * (w * y - z * x));
  *yaw = std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
}

double AngleDiff(double a, double b) { return std::remainder(a - b, 2 * M_PI); }

struct Checked {
  int imu = 0, gps = 0, mag = 0, baro = 0, air = 0, attitude = 0, position = 0, velocity = 0, wind = 0;
};

// Compares every mapped topic's records with the reference's rows; counts the rows compared in n.
void CompareValues(const Collect& c, const Reference& ref, Checked* out) {
  Checked& n = *out;
  constexpr double kTimeTol_s = 1e-9;
  for (const auto& [key, rows] : ref.values) {
    const std::string& topic = key.first;
    const int multi = key.second;
    for (const auto& [i, row] : rows) {
      SCOPED_TRACE(topic + " #" + std::to_string(multi) + " row " + std::to_string(i));
      if (topic == "sensor_combined") {
        const auto it = c.imu.find({"sensor_combined", multi});
        ASSERT_NE(it, c.imu.end());
        ASSERT_LT(i, it->second.size());
        const fl::ImuRecord& r = it->second[i];
        EXPECT_NEAR(r.t_s, V(row, "timestamp") * 1e-6, kTimeTol_s);
        const double dtg = IntervalS(V(row, "gyro_integral_dt")),
                     dta = IntervalS(V(row, "accelerometer_integral_dt"));
        EXPECT_TRUE(r.has_rate && r.has_delta);
        EXPECT_NEAR(r.dt_s, dtg, 1e-12);
        for (int k = 0; k < 3; ++k) {
          const std::string ks = "[" + std::to_string(k) + "]";
          EXPECT_EQ(r.gyro_body_radps[k], V(row, "gyro_rad" + ks));
          EXPECT_EQ(r.accel_body_mps2[k], V(row, "accelerometer_m_s2" + ks));
          EXPECT_NEAR(r.dtheta_body_rad[k], V(row, "gyro_rad" + ks) * dtg, 1e-15);
          EXPECT_NEAR(r.dvel_body_mps[k], V(row, "accelerometer_m_s2" + ks) * dta, 1e-12);
        }
        ++n.imu;
      } else if (topic == "vehicle_gps_position") {
        const auto& recs = c.gps.at({topic, multi});
        ASSERT_LT(i, recs.size());
        const fl::GpsRecord& r = recs[i];
        EXPECT_NEAR(r.t_s, SampleTimeS(row), kTimeTol_s);
        EXPECT_NEAR(r.lat_deg, V(row, "lat") * 1e-7, 1e-12);
        EXPECT_NEAR(r.lon_deg, V(row, "lon") * 1e-7, 1e-12);
        EXPECT_NEAR(r.alt_msl_m, V(row, "alt") / 1000.0, 1e-9);
        EXPECT_NEAR(r.alt_ellipsoid_m, V(row, "alt_ellipsoid") / 1000.0, 1e-9);
        EXPECT_EQ(r.hacc_m, V(row, "eph"));
        EXPECT_EQ(r.vacc_m, V(row, "epv"));
        EXPECT_EQ(r.sacc_mps, V(row, "s_variance_m_s"));
        EXPECT_EQ(r.fix_type, static_cast<int>(V(row, "fix_type")));
        EXPECT_EQ(r.num_sats, static_cast<int>(V(row, "satellites_used")));
        EXPECT_EQ(r.time_utc_us, V(row, "time_utc_usec"));
        if (V(row, "vel_ned_valid") != 0) {
          EXPECT_EQ(r.vel_ned_mps[0], V(row, "vel_n_m_s"));
          EXPECT_EQ(r.vel_ned_mps[1], V(row, "vel_e_m_s"));
          EXPECT_EQ(r.vel_ned_mps[2], V(row, "vel_d_m_s"));
        } else {
          EXPECT_TRUE(std::isnan(r.vel_ned_mps[0]));
        }
        ++n.gps;
      } else if (topic == "vehicle_magnetometer") {
        const auto& recs = c.mag.at({topic, multi});
        ASSERT_LT(i, recs.size());
        EXPECT_NEAR(recs[i].t_s, SampleTimeS(row), kTimeTol_s);
        for (int k = 0; k < 3; ++k) {
          EXPECT_NEAR(recs[i].field_body_ut[k], V(row, "magnetometer_ga[" + std::to_string(k) + "]") * 100.0,
                      1e-9);
        }
        ++n.mag;
      } else if (topic == "vehicle_air_data") {
        const auto& recs = c.baro.at({topic, multi});
        ASSERT_LT(i, recs.size());
        EXPECT_NEAR(recs[i].t_s, SampleTimeS(row), kTimeTol_s);
        EXPECT_EQ(recs[i].pressure_pa, V(row, "baro_pressure_pa"));
        EXPECT_EQ(recs[i].temperature_c, V(row, "baro_temp_celcius"));
        EXPECT_EQ(recs[i].alt_m, V(row, "baro_alt_meter"));
        ++n.baro;
      } else if (topic == "airspeed") {
        const auto& recs = c.air.at({topic, multi});
        ASSERT_LT(i, recs.size());
        EXPECT_NEAR(recs[i].t_s, V(row, "timestamp") * 1e-6, kTimeTol_s);
        EXPECT_EQ(recs[i].ias_mps, V(row, "indicated_airspeed_m_s"));
        EXPECT_EQ(recs[i].tas_mps, V(row, "true_airspeed_m_s"));
        EXPECT_EQ(recs[i].temperature_c, V(row, "air_temperature_celsius"));
        ++n.air;
      } else if (topic == "vehicle_attitude") {
        const auto& recs = c.onboard.at({topic, multi});
        ASSERT_LT(i, recs.size());
        double roll, pitch, yaw;
        const double w = V(row, "q[0]"), x = V(row, "q[1]"), y = V(row, "q[2]"), z = V(row, "q[3]");
        const double norm = std::sqrt(w * w + x * x + y * y + z * z);
        EulerClosedForm(w / norm, x / norm, y / norm, z / norm, &roll, &pitch, &yaw);
        EXPECT_NEAR(AngleDiff(recs[i].roll_rad, roll), 0, 1e-9);
        EXPECT_NEAR(AngleDiff(recs[i].pitch_rad, pitch), 0, 1e-9);
        EXPECT_NEAR(AngleDiff(recs[i].yaw_rad, yaw), 0, 1e-9);
        ++n.attitude;
      } else if (topic == "vehicle_global_position") {
        const auto& recs = c.onboard.at({topic, multi});
        ASSERT_LT(i, recs.size());
        EXPECT_EQ(recs[i].lat_deg, V(row, "lat"));
        EXPECT_EQ(recs[i].lon_deg, V(row, "lon"));
        EXPECT_EQ(recs[i].alt_msl_m, V(row, "alt"));
        ++n.position;
      } else if (topic == "vehicle_local_position") {
        const auto& recs = c.onboard.at({topic, multi});
        ASSERT_LT(i, recs.size());
        if (V(row, "v_xy_valid") != 0) {
          EXPECT_EQ(recs[i].vel_ned_mps[0], V(row, "vx"));
          EXPECT_EQ(recs[i].vel_ned_mps[1], V(row, "vy"));
        }
        if (V(row, "v_z_valid") != 0) {
          EXPECT_EQ(recs[i].vel_ned_mps[2], V(row, "vz"));
        }
        ++n.velocity;
      } else if (topic == "wind_estimate" || topic == "wind") {
        const auto& recs = c.onboard.at({"wind", multi});
        ASSERT_LT(i, recs.size());
        EXPECT_EQ(recs[i].wind_ned_mps[0], V(row, "windspeed_north"));
        EXPECT_EQ(recs[i].wind_ned_mps[1], V(row, "windspeed_east"));
        ++n.wind;
      }
    }
  }
}

// Counts, timestamps, parameters, info and dropouts equal, then the values (CompareValues).
void CompareWithReference(const Reference& ref, const Read& r, Checked* n) {
  EXPECT_TRUE(r.ok) << r.report.first_error;
  EXPECT_EQ(r.report.first_error, "");
  EXPECT_FALSE(r.report.truncated);
  EXPECT_EQ(r.report.bad_messages, 0u);
  EXPECT_EQ(r.report.unknown_messages, 0u);
  EXPECT_EQ(r.report.skipped_bytes, 0u);
  EXPECT_GT(ref.data, 0u);
  EXPECT_EQ(r.sink.data, ref.data);
  std::size_t topics = 0;
  for (const auto& [key, c] : ref.counts) {
    SCOPED_TRACE(key.first + " #" + std::to_string(key.second));
    const auto it = r.sink.counts.find(key);
    ASSERT_NE(it, r.sink.counts.end());
    EXPECT_EQ(it->second.n, c.n);
    EXPECT_NEAR(it->second.first_s * 1e6, c.first_us, 1e-3);
    EXPECT_NEAR(it->second.last_s * 1e6, c.last_us, 1e-3);
    ++topics;
  }
  EXPECT_EQ(r.sink.counts.size(), topics);
  // Records per topic: one per data message of the topic that feeds them.
  const auto expect_records = [&](const auto& recs, const std::string& source, const std::string& topic) {
    for (const auto& [key, c] : ref.counts) {
      if (key.first != topic) continue;
      const auto it = recs.find({source, key.second});
      EXPECT_TRUE(it != recs.end() && it->second.size() == c.n) << topic << " #" << key.second;
    }
  };
  expect_records(r.sink.imu, "sensor_combined", "sensor_combined");
  expect_records(r.sink.gps, "vehicle_gps_position", "vehicle_gps_position");
  expect_records(r.sink.mag, "vehicle_magnetometer", "vehicle_magnetometer");
  expect_records(r.sink.baro, "vehicle_air_data", "vehicle_air_data");
  expect_records(r.sink.air, "airspeed", "airspeed");
  expect_records(r.sink.onboard, "vehicle_attitude", "vehicle_attitude");
  expect_records(r.sink.onboard, "vehicle_global_position", "vehicle_global_position");
  expect_records(r.sink.onboard, "vehicle_local_position", "vehicle_local_position");
  expect_records(r.sink.onboard, "wind", "wind_estimate");
  // The older sensor_combined carries the magnetometer: a record for each row that holds a sample.
  for (const auto& [key, fields] : ref.valid) {
    const auto f = fields.find("magnetometer_timestamp_relative");
    if (key.first != "sensor_combined" || f == fields.end()) continue;
    const auto it = r.sink.mag.find({"sensor_combined", key.second});
    EXPECT_EQ(it == r.sink.mag.end() ? 0u : it->second.size(), f->second);
  }
  EXPECT_EQ(r.sink.params.size(), ref.params.size());
  for (const auto& [name, v] : ref.params) {
    const auto it = r.sink.params.find(name);
    ASSERT_NE(it, r.sink.params.end()) << name;
    EXPECT_EQ(it->second, v) << name;
  }
  for (const auto& [key, v] : ref.infos) {
    std::string got = r.sink.LastInfo(key), esc;
    for (const char ch : got) esc += ch == '\n' ? std::string("\\n") : std::string(1, ch);
    EXPECT_EQ(esc, v) << key;
  }
  std::map<std::string, std::vector<std::size_t>> multi_ref, multi_got;
  for (const auto& [key, len] : ref.info_multi) multi_ref[key].push_back(len);
  for (const auto& [key, v] : r.sink.infos) {
    if (multi_ref.count(key) != 0) multi_got[key].push_back(v.size());
  }
  EXPECT_EQ(multi_got, multi_ref);
  EXPECT_EQ(r.report.dropouts, ref.dropouts);
  EXPECT_NEAR(r.report.dropout_s * 1000.0, static_cast<double>(ref.dropout_ms), 1e-9);
  CompareValues(r.sink, ref, n);
}

Read ReadPath(const std::string& path) { return ReadBytes(ReadWholeFile(path)); }

struct Msg {
  std::size_t offset;
  std::uint16_t size;
  char type;
};

// The message framing (uint16 size, uint8 type after the 16-byte header), walked here for the damage tests.
std::vector<Msg> Messages(const std::string& b) {
  std::vector<Msg> out;
  std::size_t p = 16;
  while (p + 3 <= b.size()) {
    const std::uint16_t size = static_cast<std::uint16_t>(static_cast<unsigned char>(b[p]) |
                                                          static_cast<unsigned char>(b[p + 1]) << 8);
    if (p + 3 + size > b.size()) break;
    out.push_back({p, size, b[p + 2]});
    p += 3 + size;
  }
  return out;
}

// The IMU, GPS, magnetometer, baro, airspeed and attitude rows were all compared.
void ExpectEverySensorCompared(const Checked& n) {
  EXPECT_GT(n.imu, 0);
  EXPECT_GT(n.gps, 0);
  EXPECT_GT(n.mag, 0);
  EXPECT_GT(n.baro, 0);
  EXPECT_GT(n.air, 0);
  EXPECT_GT(n.attitude, 0);
}

#define SKIP_WITHOUT(path) \
  if (!Exists(path)) GTEST_SKIP() << path << " is not here (../shared/data/flight/ulog): skipped"

TEST(ULogReader, SampleLogSmallEqualsIndependentReader) {
  // GIVEN the real CubeOrange VTOL log (ground, 6.5 s): IMU, GPS, magnetometer, baro, airspeed, EKF2 output
  const std::string path = kShared + "sample_log_small.ulg";
  SKIP_WITHOUT(path);
  const Read r = ReadPath(path);
  Checked n;
  CompareWithReference(RunReference(path), r, &n);
  ExpectEverySensorCompared(n);
  EXPECT_GT(n.velocity, 0);
  EXPECT_GT(n.wind, 0);
  // THEN the vehicle and the figures a pilot knows: sys_name, the board, a plausible position and pressure
  EXPECT_EQ(r.sink.LastInfo("sys_name"), "PX4");
  EXPECT_EQ(r.sink.LastInfo("ver_hw"), "CUBEPILOT_CUBEORANGE");
  const auto& gps = r.sink.gps.at({"vehicle_gps_position", 0});
  EXPECT_GT(gps.back().num_sats, 5);
  EXPECT_GE(gps.back().fix_type, 3);
  EXPECT_TRUE(std::abs(gps.back().lat_deg) <= 90 && std::abs(gps.back().lon_deg) <= 180);
  const auto& baro = r.sink.baro.at({"vehicle_air_data", 0});
  EXPECT_NEAR(baro.back().pressure_pa, 101325.0, 15000.0);
  // AND the raw sensor topics stand back for the primary ones (sensor_mag, differential_pressure,
  // sensor_accel)
  EXPECT_EQ(r.sink.mag.count({"sensor_mag", 0}), 0u);
  EXPECT_EQ(r.sink.air.count({"differential_pressure", 0}), 0u);
  EXPECT_EQ(r.sink.imu.size(), 1u);
  // AND the airspeed ratio is among the parameters
  EXPECT_EQ(r.sink.params.count("ASPD_SCALE") + r.sink.params.count("ASPD_SCALE_1"), 1u);
}

TEST(ULogReader, SampleBenchLogEqualsIndependentReader) {
  // GIVEN the older bench log: sensor_combined with float integration intervals and the magnetometer in it
  const std::string path = kShared + "sample.ulg";
  SKIP_WITHOUT(path);
  const Read r = ReadPath(path);
  Checked n;
  CompareWithReference(RunReference(path), r, &n);
  EXPECT_GT(n.imu, 0);
  EXPECT_GT(n.attitude, 0);
  EXPECT_GT(r.sink.mag.at({"sensor_combined", 0}).size(), 17000u);
  EXPECT_EQ(r.report.dropouts, 4u);
  // The magnetometer's gauss to microtesla at the first row (0.1216617 G), as the independent reader read it.
  EXPECT_NEAR(r.sink.mag.at({"sensor_combined", 0}).front().field_body_ut[0], 12.16617, 1e-4);
}

TEST(ULogReader, AppendedDataIsRead) {
  // GIVEN a log with three appended sections (crash dumps written after the log's first end)
  const std::string path = kShared + "sample_appended_multiple.ulg";
  SKIP_WITHOUT(path);
  const Read r = ReadPath(path);
  const Reference ref = RunReference(path);
  ASSERT_EQ(ref.appended.size(), 3u);
  Checked n;
  CompareWithReference(ref, r, &n);
  EXPECT_GT(n.wind, 0);
  // THEN each appended section's hardfault dump arrives whole (17,424-byte char values as declared)
  std::vector<std::size_t> dumps;
  for (const auto& kv : r.sink.infos) {
    if (kv.first == "hardfault_plain") dumps.push_back(kv.second.size());
  }
  ASSERT_EQ(dumps.size(), 3u);
  EXPECT_EQ(r.report.bytes, ReadWholeFile(path).size());
}

TEST(ULogReader, AppendedDataAfterAnUnfinishedMessageIsReadWhereItStarts) {
  // GIVEN the excerpt flagged "data appended" (incompat_flags[0] bit 0), ending in a message the logger did
  // not finish (its header claims 300 bytes, 40 follow), then an appended section: the excerpt's last 10 data
  // messages again, at the offset the flag-bits message gives
  const std::string full = ReadWholeFile(kExcerpt);
  ASSERT_EQ(full[16 + 2], 'B');
  const std::vector<Msg> msgs = Messages(full);
  std::string tail;
  int copied = 0;
  for (auto it = msgs.rbegin(); it != msgs.rend() && copied < 10; ++it) {
    if (it->type != 'D') continue;
    tail = full.substr(it->offset, 3u + it->size) + tail;
    ++copied;
  }
  std::string log = full;
  const std::string unfinished = std::string("\x2c\x01", 2) + "D" + std::string(40, '\xaa');
  const std::uint64_t appended_at = full.size() + unfinished.size();
  log[16 + 3 + 8] = 0x01;
  for (int k = 0; k < 8; ++k) log[16 + 3 + 16 + k] = static_cast<char>(appended_at >> (8 * k));
  log += unfinished + tail;
  const std::string path = tn::test::TempPath("appended.ulg");
  {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    ASSERT_EQ(std::fwrite(log.data(), 1, log.size(), f), log.size());
    std::fclose(f);
  }
  // THEN both readers read the main data and the appended section, and nothing is reported damaged
  const Read r = ReadBytes(log);
  const Read clean = ReadBytes(full);
  Checked n;
  CompareWithReference(RunReference(path), r, &n);
  EXPECT_EQ(r.sink.data, clean.sink.data + 10);
  EXPECT_EQ(r.report.bytes, log.size());
}

TEST(ULogReader, ExcerptEqualsIndependentReader) {
  // GIVEN the definitions and the first part of sample_log_small.ulg, cut at a message boundary (tests/data)
  const Read r = ReadPath(kExcerpt);
  Checked n;
  CompareWithReference(RunReference(kExcerpt), r, &n);
  ExpectEverySensorCompared(n);
  EXPECT_GT(r.sink.params.size(), 900u);
  EXPECT_EQ(r.report.format, fl::Format::kULog);
}

// --- a log written here from the format description
// ---------------------------------------------------------

// Builds a ULog byte by byte (little-endian, PX4's "ULog File Format"): the newer topic versions and the
// topics that stand in when the primary ones are absent, which the shared logs do not have.
class LogWriter {
 public:
  explicit LogWriter(std::uint64_t start_us) {
    out_ = std::string("ULog\x01\x12\x35\x01", 8);
    Put(start_us, 8);
    Message('B', std::string(40, '\0'));
  }
  void Message(char type, const std::string& body) {
    Put(body.size(), 2);
    out_ += type;
    out_ += body;
  }
  void Format(const std::string& def) { Message('F', def); }
  void Subscribe(std::uint8_t multi, std::uint16_t id, const std::string& topic) {
    Message('A', Le(multi, 1) + Le(id, 2) + topic);
  }
  void Data(std::uint16_t id, const std::string& payload) { Message('D', Le(id, 2) + payload); }
  static std::string KeyValue(const std::string& type_key, const std::string& value) {
    return Le(type_key.size(), 1) + type_key + value;
  }
  static std::string Le(std::uint64_t v, int n) {
    std::string b;
    for (int k = 0; k < n; ++k) b += static_cast<char>(v >> (8 * k));
    return b;
  }
  static std::string F32(float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    return Le(u, 4);
  }
  static std::string F64(double d) {
    std::uint64_t u;
    std::memcpy(&u, &d, 8);
    return Le(u, 8);
  }
  const std::string& bytes() const { return out_; }

 private:
  void Put(std::uint64_t v, int n) { out_ += Le(v, n); }
  std::string out_;
};

TEST(ULogReader, NewerVersionsFallbackTopicsAndEveryMessageType) {
  using W = LogWriter;
  W w(1000000);
  // Info, parameters (initial), a default parameter, a multi-part info value.
  w.Message('I', W::KeyValue("char[8] sys_name", "SynthPX4"));
  w.Message('I', W::KeyValue("uint32_t ver_sw_release", W::Le(0x010E00FF, 4)));
  w.Message('P', W::KeyValue("float ASPD_SCALE", W::F32(1.05f)));
  w.Message('P', W::KeyValue("int32_t SYS_AUTOSTART", W::Le(4001, 4)));
  w.Message('Q', W::Le(1, 1) + W::KeyValue("float ASPD_SCALE", W::F32(1.0f)));
  w.Message('M', W::Le(0, 1) + W::KeyValue("char[5] boot", "hello"));
  w.Message('M', W::Le(1, 1) + W::KeyValue("char[6] boot", " world"));
  // Newer definitions: sensor_gps in double degrees and metres, the raw sensors, estimator_status's states,
  // and a nested type with its own padding (20 bytes: 8 + 2 x (2 + 2 padding) + 4).
  w.Format(
      "sensor_gps:uint64_t timestamp;uint64_t timestamp_sample;double latitude_deg;double longitude_deg;"
      "double altitude_msl_m;double altitude_ellipsoid_m;float eph;float epv;float s_variance_m_s;"
      "float vel_n_m_s;float vel_e_m_s;float vel_d_m_s;bool vel_ned_valid;uint8_t fix_type;"
      "uint8_t satellites_used;uint8_t[5] _padding0;");
  w.Format(
      "sensor_accel:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;float y;float z;"
      "float temperature;uint32_t error_count;uint8_t[4] _padding0;");
  w.Format(
      "sensor_gyro:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;float y;float z;"
      "float temperature;uint32_t error_count;");
  w.Format(
      "sensor_mag:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;float y;float z;"
      "float temperature;uint32_t error_count;bool is_external;uint8_t[7] _padding0;");
  w.Format(
      "differential_pressure:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;"
      "float differential_pressure_pa;float temperature;uint32_t error_count;");
  w.Format("estimator_status:uint64_t timestamp;float[24] states;");
  w.Format("nest_outer:uint64_t timestamp;nest_inner[2] inner;float f;");
  w.Format("nest_inner:uint16_t a;uint8_t[2] _padding0;");
  w.Subscribe(0, 1, "sensor_gps");
  w.Subscribe(0, 2, "sensor_accel");
  w.Subscribe(1, 3, "sensor_accel");
  w.Subscribe(0, 4, "sensor_gyro");
  w.Subscribe(1, 5, "sensor_gyro");
  w.Subscribe(0, 6, "sensor_mag");
  w.Subscribe(0, 7, "differential_pressure");
  w.Subscribe(0, 8, "estimator_status");
  w.Subscribe(0, 9, "nest_outer");
  const auto t = [](double s) { return W::Le(static_cast<std::uint64_t>(std::llround(s * 1e6)), 8); };
  // GPS at 2.0 s (sampled at 1.9 s): 47.3977419 N, 8.5455938 E, 488.2 m AMSL, 535.6 m ellipsoidal.
  w.Data(1, t(2.0) + t(1.9) + W::F64(47.3977419) + W::F64(8.5455938) + W::F64(488.2) + W::F64(535.6) +
                W::F32(0.8f) + W::F32(1.2f) + W::F32(0.15f) + W::F32(3.5f) + W::F32(-1.25f) + W::F32(0.5f) +
                W::Le(1, 1) + W::Le(6, 1) + W::Le(17, 1));  // trailing padding not written
  // Accelerometers then gyros of two instances (the gyro takes its instance's latest accelerometer sample).
  const auto xyz = [](float x, float y, float z) { return W::F32(x) + W::F32(y) + W::F32(z); };
  w.Data(2, t(2.001) + t(2.0005) + W::Le(11, 4) + xyz(0.1f, -0.2f, -9.81f) + W::F32(35.5f) + W::Le(0, 4));
  w.Data(3, t(2.001) + t(2.0006) + W::Le(12, 4) + xyz(0.3f, 0.4f, -9.7f) + W::F32(36.5f) + W::Le(0, 4));
  w.Data(4, t(2.002) + t(2.0015) + W::Le(21, 4) + xyz(0.01f, 0.02f, -0.03f) + W::F32(40.0f) + W::Le(0, 4));
  w.Data(5, t(2.002) + t(2.0016) + W::Le(22, 4) + xyz(-0.01f, 0.05f, 0.07f) + W::F32(41.0f) + W::Le(0, 4));
  // Raw magnetometer (gauss), differential pressure, estimator states (wind north/east = states 22/23).
  w.Data(6, t(2.003) + t(2.0025) + W::Le(31, 4) + xyz(0.21f, -0.02f, 0.43f) + W::F32(30.0f) + W::Le(0, 4) +
                W::Le(1, 1));
  w.Data(7, t(2.004) + t(2.0035) + W::Le(41, 4) + W::F32(123.5f) + W::F32(18.25f) + W::Le(0, 4));
  std::string states;
  for (int k = 0; k < 24; ++k) states += W::F32(k == 22 ? 4.5f : k == 23 ? -2.25f : 0.0f);
  w.Data(8, t(2.005) + states);
  w.Data(9, t(2.006) + W::Le(7, 2) + W::Le(0, 2) + W::Le(9, 2) + W::Le(0, 2) + W::F32(1.5f));
  w.Data(9, t(2.007) + W::Le(7, 2) + W::Le(0, 2) + W::Le(9, 2) + W::Le(0, 2));  // 4 bytes short
  // Logged strings, a dropout, a parameter change at 3.0 s, a removed subscription, a sync.
  w.Message('L', W::Le('6', 1) + t(2.5) + "takeoff detected");
  w.Message('C', W::Le('4', 1) + W::Le(3, 2) + t(2.6) + "tagged text");
  w.Message('O', W::Le(250, 2));
  w.Data(8, t(3.0) + states);
  w.Message('P', W::KeyValue("float ASPD_SCALE", W::F32(1.10f)));
  w.Message('R', W::Le(6, 2));
  w.Data(6, t(3.1) + t(3.1) + W::Le(31, 4) + xyz(0, 0, 0) + W::F32(0) + W::Le(0, 4) + W::Le(0, 1));
  w.Message('S', std::string("\x2F\x73\x13\x20\x25\x0C\xBB\x12", 8));

  struct Sink : Collect {
    std::vector<std::pair<double, std::string>> param_log;
    void OnParam(double t_s, const std::string& name, double value) override {
      Collect::OnParam(t_s, name, value);
      param_log.emplace_back(t_s, name);
    }
  };
  Sink c;
  std::string copy = w.bytes();
  std::FILE* f = ::fmemopen(&copy[0], copy.size(), "rb");
  ASSERT_NE(f, nullptr);
  fl::ReadReport rep;
  ASSERT_TRUE(fl::ReadULog(f, c, rep)) << rep.first_error;
  std::fclose(f);

  // GPS in degrees and metres as written; time = timestamp_sample.
  const auto& gps = c.gps.at({"sensor_gps", 0});
  ASSERT_EQ(gps.size(), 1u);
  EXPECT_EQ(gps[0].t_s, 1.9);
  EXPECT_EQ(gps[0].lat_deg, 47.3977419);
  EXPECT_EQ(gps[0].lon_deg, 8.5455938);
  EXPECT_EQ(gps[0].alt_msl_m, 488.2);
  EXPECT_EQ(gps[0].alt_ellipsoid_m, 535.6);
  EXPECT_EQ(gps[0].hacc_m, 0.8f);
  EXPECT_EQ(gps[0].vacc_m, 1.2f);
  EXPECT_EQ(gps[0].sacc_mps, 0.15f);
  EXPECT_EQ(gps[0].vel_ned_mps[0], 3.5f);
  EXPECT_EQ(gps[0].vel_ned_mps[1], -1.25f);
  EXPECT_EQ(gps[0].vel_ned_mps[2], 0.5f);
  EXPECT_EQ(gps[0].fix_type, 6);
  EXPECT_EQ(gps[0].num_sats, 17);
  // One IMU record per gyro sample, with its instance's accelerometer.
  ASSERT_EQ(c.imu.size(), 2u);
  const auto& imu1 = c.imu.at({"sensor_gyro+sensor_accel", 1});
  ASSERT_EQ(imu1.size(), 1u);
  EXPECT_NEAR(imu1[0].t_s, 2.0016, 1e-12);
  EXPECT_EQ(imu1[0].gyro_body_radps[1], 0.05f);
  EXPECT_EQ(imu1[0].accel_body_mps2[2], -9.7f);
  EXPECT_EQ(imu1[0].temperature_c, 41.0);
  EXPECT_EQ(c.imu.at({"sensor_gyro+sensor_accel", 0})[0].accel_body_mps2[0], 0.1f);
  // The raw magnetometer in microtesla (0.21 G = 21 uT); after its removal its data is unknown.
  const auto& mag = c.mag.at({"sensor_mag", 0});
  ASSERT_EQ(mag.size(), 1u);
  EXPECT_NEAR(mag[0].field_body_ut[0], 21.0, 1e-5);
  EXPECT_NEAR(mag[0].field_body_ut[2], 43.0, 1e-5);
  EXPECT_EQ(rep.unknown_messages, 1u);
  // Differential pressure without an airspeed topic.
  const auto& air = c.air.at({"differential_pressure", 0});
  ASSERT_EQ(air.size(), 1u);
  EXPECT_EQ(air[0].diff_pressure_pa, 123.5);
  EXPECT_EQ(air[0].temperature_c, 18.25);
  EXPECT_TRUE(std::isnan(air[0].ias_mps));
  // Wind from EKF2's states 22 and 23 without a wind topic.
  const auto& wind = c.onboard.at({"estimator_status", 0});
  ASSERT_EQ(wind.size(), 2u);
  EXPECT_EQ(wind[0].wind_ned_mps[0], 4.5);
  EXPECT_EQ(wind[0].wind_ned_mps[1], -2.25);
  // Nested type: 20 bytes decoded, 16 bytes refused as short and named.
  EXPECT_EQ(c.counts.at({"nest_outer", 0}).n, 1u);
  EXPECT_EQ(rep.bad_messages, 1u);
  EXPECT_NE(rep.first_error.find("'nest_outer' is 16 bytes, its definition 20"), std::string::npos)
      << rep.first_error;
  // Info: text as written, numbers in decimal, the multi-part value joined; logged strings under "log".
  EXPECT_EQ(c.LastInfo("sys_name"), "SynthPX4");
  EXPECT_EQ(c.LastInfo("ver_sw_release"), "17694975");
  EXPECT_EQ(c.LastInfo("boot"), "hello world");
  std::vector<std::string> logs;
  for (const auto& kv : c.infos) {
    if (kv.first == "log") logs.push_back(kv.second);
  }
  EXPECT_EQ(logs, (std::vector<std::string>{"takeoff detected", "tagged text"}));
  // Parameters: the initial ones at the log's start, the change at the last data time before it; no default.
  ASSERT_EQ(c.param_log.size(), 3u);
  EXPECT_EQ(c.param_log[0].first, 1.0);
  EXPECT_EQ(c.param_log[2].first, 3.0);
  EXPECT_EQ(c.params.at("ASPD_SCALE"), 1.10f);
  EXPECT_EQ(c.params.at("SYS_AUTOSTART"), 4001.0);
  EXPECT_EQ(rep.dropouts, 1u);
  EXPECT_DOUBLE_EQ(rep.dropout_s, 0.25);
  EXPECT_FALSE(rep.truncated);
  EXPECT_EQ(rep.bytes, w.bytes().size());
}

// --- bounded memory ----------------------------------------------------------------------------------------

// A ULog stream made on the fly: the excerpt's definitions and subscriptions, then its data messages over and
// over until `total` bytes (the reader sees one long log; nothing of it is ever held in memory here).
struct GeneratedLog {
  std::string head, data;
  std::uint64_t total = 0, pos = 0;
};

ssize_t GeneratedRead(void* cookie, char* buf, std::size_t n) {
  GeneratedLog& g = *static_cast<GeneratedLog*>(cookie);
  std::size_t done = 0;
  while (done < n && g.pos < g.total) {
    const std::string& src = g.pos < g.head.size() ? g.head : g.data;
    const std::uint64_t at = g.pos < g.head.size() ? g.pos : (g.pos - g.head.size()) % g.data.size();
    std::size_t k = static_cast<std::size_t>(src.size() - at);
    if (k > n - done) k = n - done;
    if (k > g.total - g.pos) k = static_cast<std::size_t>(g.total - g.pos);
    std::memcpy(buf + done, src.data() + at, k);
    done += k;
    g.pos += k;
  }
  return static_cast<ssize_t>(done);
}

long ResidentKb() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (f == nullptr) return -1;
  char line[256];
  long kb = -1;
  while (std::fgets(line, sizeof line, f)) {
    if (std::strncmp(line, "VmRSS:", 6) == 0) kb = std::strtol(line + 6, nullptr, 10);
  }
  std::fclose(f);
  return kb;
}

// Counts only, as a summary would.
class CountSink : public fl::FlightLogSink {
 public:
  std::uint64_t imu = 0, data = 0;
  void OnImu(const fl::ImuRecord&) override { ++imu; }
  void OnMessage(const std::string&, int, double) override { ++data; }
};

TEST(ULogReader, MemoryStaysFlatOnALongLog) {
  // GIVEN a generated log of TETRANAV_ULOG_STREAM_MB megabytes (32 unless set; 1024 for the 1 GB figure in
  // docs/performance.md) made of the excerpt's data messages repeated, whole messages only
  const std::string full = ReadWholeFile(kExcerpt);
  GeneratedLog g;
  std::size_t first_data = 0;
  for (const Msg& m : Messages(full)) {
    if (m.type == 'D' && first_data == 0) first_data = m.offset;
    if (m.type == 'D') g.data += full.substr(m.offset, 3u + m.size);
  }
  g.head = full.substr(0, first_data);
  for (const Msg& m : Messages(full)) {
    if (m.offset > first_data && m.type == 'A') g.head += full.substr(m.offset, 3u + m.size);
  }
  const char* env = std::getenv("TETRANAV_ULOG_STREAM_MB");
  const std::uint64_t mb = env ? std::strtoull(env, nullptr, 10) : 32;
  const std::uint64_t reps = (mb << 20) / g.data.size();
  g.total = g.head.size() + reps * g.data.size();
  cookie_io_functions_t io{};
  io.read = GeneratedRead;
  std::FILE* f = ::fopencookie(&g, "r", io);
  ASSERT_NE(f, nullptr);
  const long before_kb = ResidentKb();
  CountSink sink;
  fl::ReadReport rep;
  EXPECT_TRUE(fl::ReadULog(f, sink, rep)) << rep.first_error;
  const long after_kb = ResidentKb();
  std::fclose(f);
  // THEN every message is decoded and the process grew by less than 4 MB (the read window, the tables)
  EXPECT_EQ(rep.bytes, g.total);
  EXPECT_EQ(rep.first_error, "");
  EXPECT_GT(sink.data, reps * 1000);
  EXPECT_LT(after_kb - before_kb, 4096) << "resident " << before_kb << " kB -> " << after_kb << " kB";
  std::printf("%llu MB read: resident %ld kB before, %ld kB after\n", static_cast<unsigned long long>(mb),
              before_kb, after_kb);
}

// --- damaged input ---------------------------------------------------------------------------------------

std::size_t TotalRecords(const Collect& c) {
  std::size_t n = 0;
  for (const auto& kv : c.imu) n += kv.second.size();
  for (const auto& kv : c.onboard) n += kv.second.size();
  for (const auto& kv : c.gps) n += kv.second.size();
  return n;
}

bool NamesOffset(const fl::ReadReport& rep) {
  return rep.first_error.find("at byte " + std::to_string(rep.first_error_offset)) != std::string::npos;
}

TEST(ULogReader, TruncatedAtManyOffsetsReadsTheHeadAndNamesTheEnd) {
  const std::string full = ReadWholeFile(kExcerpt);
  ASSERT_GT(full.size(), 100000u);
  const Read whole = ReadBytes(full);
  std::vector<std::size_t> boundaries;
  for (const Msg& m : Messages(full)) boundaries.push_back(m.offset);
  boundaries.push_back(full.size());
  std::vector<std::size_t> cuts;
  for (std::size_t k = 0; k <= 40; ++k) cuts.push_back(k);
  for (std::size_t k = 1; k < 150; ++k) cuts.push_back(full.size() * k / 150 + k % 7);
  std::size_t prev_cut = 0, prev_messages = 0;
  for (const std::size_t cut : cuts) {
    SCOPED_TRACE("cut at " + std::to_string(cut));
    const Read r = ReadBytes(full.substr(0, cut));
    if (cut < 16) {
      EXPECT_FALSE(r.ok);
      EXPECT_FALSE(r.report.first_error.empty());
      continue;
    }
    EXPECT_TRUE(r.ok);
    const bool at_boundary = std::find(boundaries.begin(), boundaries.end(), cut) != boundaries.end();
    EXPECT_EQ(r.report.truncated, !at_boundary);
    if (!at_boundary) {
      // The last message started before the cut: the error names where it starts.
      const auto last = std::upper_bound(boundaries.begin(), boundaries.end(), cut) - 1;
      EXPECT_EQ(r.report.first_error_offset, *last);
      EXPECT_TRUE(NamesOffset(r.report)) << r.report.first_error;
    }
    EXPECT_EQ(r.report.bytes, cut);
    EXPECT_LE(TotalRecords(r.sink), TotalRecords(whole.sink));
    if (cut > prev_cut) {
      EXPECT_GE(r.report.messages, prev_messages);
    }
    prev_cut = cut;
    prev_messages = r.report.messages;
  }
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const std::size_t p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

TEST(ULogReader, BrokenDefinitionIsNamedAndTheOtherTopicsRead) {
  const std::string full = ReadWholeFile(kExcerpt);
  const Read clean = ReadBytes(full);
  // GIVEN vehicle_attitude's definition with a field that is not "type name" (same length, framing intact)
  const std::string bad = Replace(full, "vehicle_attitude:uint64_t timestamp;float[4] q;",
                                  "vehicle_attitude:uint64_t timestamp;float[4]#q;");
  const std::size_t def_at = full.find("vehicle_attitude:uint64_t") - 3;
  const Read r = ReadBytes(bad);
  // THEN the definition is named with its offset, its data is counted bad, and every other topic is read
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.report.first_error_offset, def_at);
  EXPECT_TRUE(NamesOffset(r.report)) << r.report.first_error;
  EXPECT_NE(r.report.first_error.find("vehicle_attitude"), std::string::npos) << r.report.first_error;
  EXPECT_EQ(r.sink.onboard.count({"vehicle_attitude", 0}), 0u);
  const std::size_t att = clean.sink.onboard.at({"vehicle_attitude", 0}).size();
  EXPECT_EQ(r.report.bad_messages, 1u + 1u + att);  // the definition, its subscription, its data
  EXPECT_EQ(r.sink.imu.at({"sensor_combined", 0}).size(), clean.sink.imu.at({"sensor_combined", 0}).size());
  EXPECT_EQ(r.sink.gps.at({"vehicle_gps_position", 0}).size(),
            clean.sink.gps.at({"vehicle_gps_position", 0}).size());
}

TEST(ULogReader, UndefinedNestedTypeNamesTheSubscription) {
  const std::string full = ReadWholeFile(kExcerpt);
  // GIVEN vehicle_attitude's q declared as a nested type that no definition provides
  const std::string bad = Replace(full, "vehicle_attitude:uint64_t timestamp;float[4] q;",
                                  "vehicle_attitude:uint64_t timestamp;flaot[4] q;");
  const Read r = ReadBytes(bad);
  std::size_t sub_at = 0;
  for (const Msg& m : Messages(bad)) {
    if (m.type == 'A' && bad.compare(m.offset + 6, m.size - 3u, "vehicle_attitude") == 0) sub_at = m.offset;
  }
  ASSERT_GT(sub_at, 0u);
  EXPECT_EQ(r.report.first_error_offset, sub_at);
  EXPECT_NE(r.report.first_error.find("'flaot' is not defined"), std::string::npos) << r.report.first_error;
  EXPECT_EQ(r.sink.onboard.count({"vehicle_attitude", 0}), 0u);
  EXPECT_GT(r.sink.imu.at({"sensor_combined", 0}).size(), 100u);
}

TEST(ULogReader, UnknownMsgIdAndShortDataMessageAreCountedAndNamed) {
  const std::string full = ReadWholeFile(kExcerpt);
  const Read clean = ReadBytes(full);
  std::vector<Msg> data;
  for (const Msg& m : Messages(full)) {
    if (m.type == 'D') data.push_back(m);
  }
  ASSERT_GT(data.size(), 1000u);
  {
    // GIVEN one data message whose msg_id has no subscription
    std::string bad = full;
    const Msg m = data[data.size() / 2];
    bad[m.offset + 3] = static_cast<char>(0xfe);
    bad[m.offset + 4] = static_cast<char>(0xff);
    const Read r = ReadBytes(bad);
    EXPECT_EQ(r.report.unknown_messages, 1u);
    EXPECT_EQ(r.report.first_error_offset, m.offset);
    EXPECT_TRUE(NamesOffset(r.report)) << r.report.first_error;
    EXPECT_EQ(r.sink.data, clean.sink.data - 1);
  }
  {
    // GIVEN one sensor_combined data message 4 bytes shorter than its definition (its size field says so)
    std::string bad = full;
    std::size_t at = 0;
    const auto imu_sub = [&] {
      for (const Msg& m : Messages(full)) {
        if (m.type == 'A' && full.compare(m.offset + 6, m.size - 3u, "sensor_combined") == 0) {
          return static_cast<std::uint16_t>(static_cast<unsigned char>(full[m.offset + 4]) |
                                            static_cast<unsigned char>(full[m.offset + 5]) << 8);
        }
      }
      return std::uint16_t{0xffff};
    }();
    for (const Msg& m : data) {
      const auto id = static_cast<std::uint16_t>(static_cast<unsigned char>(full[m.offset + 3]) |
                                                 static_cast<unsigned char>(full[m.offset + 4]) << 8);
      if (id == imu_sub && m.offset > data[200].offset) {
        at = m.offset;
        bad[at] = static_cast<char>(m.size - 4);
        bad[at + 1] = static_cast<char>((m.size - 4) >> 8);
        bad.erase(at + 3 + 2 + 8, 4);  // 4 bytes out of the middle
        break;
      }
    }
    ASSERT_GT(at, 0u);
    const Read r = ReadBytes(bad);
    EXPECT_EQ(r.report.bad_messages, 1u);
    EXPECT_EQ(r.report.first_error_offset, at);
    EXPECT_NE(r.report.first_error.find("sensor_combined"), std::string::npos) << r.report.first_error;
    EXPECT_EQ(r.sink.imu.at({"sensor_combined", 0}).size() + 1,
              clean.sink.imu.at({"sensor_combined", 0}).size());
  }
}

TEST(ULogReader, DamagedHeaderIsSteppedOverAndReadingResumes) {
  const std::string full = ReadWholeFile(kExcerpt);
  const Read clean = ReadBytes(full);
  std::vector<Msg> msgs = Messages(full);
  const Msg m = msgs[msgs.size() / 2];
  std::string bad = full;
  bad[m.offset] = bad[m.offset + 1] = bad[m.offset + 2] = '\0';  // size 0, type 0
  const Read r = ReadBytes(bad);
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.report.first_error_offset, m.offset);
  EXPECT_TRUE(NamesOffset(r.report)) << r.report.first_error;
  EXPECT_GT(r.report.skipped_bytes, 0u);
  // Reading resumed after the damage: all but a few messages are decoded.
  EXPECT_GE(r.sink.data + 5, clean.sink.data);
}

TEST(ULogReader, RandomBytesNeverCrash) {
  std::mt19937 rng(22);
  const std::string head = ReadWholeFile(kExcerpt).substr(0, 16);
  for (int trial = 0; trial < 300; ++trial) {
    std::string b = trial % 3 == 0 ? std::string() : head;
    const std::size_t n = rng() % 8192;
    for (std::size_t k = 0; k < n; ++k) b.push_back(static_cast<char>(rng()));
    const Read r = ReadBytes(b);
    EXPECT_EQ(r.ok, b.size() >= 16 && b.compare(0, 7, head, 0, 7) == 0 &&
                        r.report.first_error.find("incompatible") == std::string::npos);
    if (!r.report.first_error.empty()) {
      EXPECT_TRUE(NamesOffset(r.report)) << r.report.first_error;
    }
    EXPECT_LE(r.report.bytes, b.size());
  }
}

TEST(ULogReader, NotULogIsRefused) {
  const Read r = ReadBytes("FMT,128,89,FMT,BBnNZ,Type,Length,Name,Format,Columns\n");
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.report.first_error.find("not a ULog file"), std::string::npos);
  EXPECT_EQ(r.report.format, fl::Format::kUnknown);
  EXPECT_EQ(r.sink.data, 0u);
}

TEST(ULogReader, UnknownIncompatibleFlagIsRefused) {
  // GIVEN a header and a flag-bits message with an incompatible flag this reader does not know (bit 1)
  std::string b = ReadWholeFile(kExcerpt).substr(0, 16);
  std::string flags(40, '\0');
  flags[8] = 0x02;
  b += std::string("\x28\x00", 2) + "B" + flags;
  const Read r = ReadBytes(b);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.report.first_error_offset, 16u);
  EXPECT_NE(r.report.first_error.find("incompatible"), std::string::npos);
}

}  // namespace
