// The DataFlash reader against an independent reader (tests/host_sim/flightlog/dataflash_reference.py:
// Python's struct module, written from the format description) on the shared ArduCopter log and on its
// excerpt in tests/data; the text form of the same log; damaged logs (truncated, damaged FMT, unknown type,
// garbage, no GPS, no IMU).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "host_sim/flightlog/dataflash_reader.hpp"
#include "host_sim/flightlog/flight_import.hpp"
#include "host_sim/flightlog/flight_log.hpp"
#include "tests/host_sim/tool_run.hpp"

namespace {

using tn::flightlog::DfMessage;
using tn::flightlog::ReadReport;

const std::string kExcerpt = TETRANAV_TEST_DATA_DIR "/flight/log171_head.bin";
const std::string kSharedDir = TETRANAV_SOURCE_DIR "/../shared/data/flight/log171/";
const std::string kShared = kSharedDir + "log171.bin";
const std::string kReference =
    "python3 " TETRANAV_SOURCE_DIR "/tests/host_sim/flightlog/dataflash_reference.py";

bool Exists(const std::string& p) { return static_cast<bool>(std::ifstream(p)); }

// What the independent reader prints: message counts, per-field sums and first values.
struct Expected {
  std::map<std::string, long long> count;
  std::map<std::string, double> sum, first;  // "NAME.Field"
};

Expected RunReference(const std::string& log) {
  Expected e;
  const tn::test::ToolResult r = tn::test::RunCommand(kReference + " '" + log + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(r.out);
  std::string kind, name, field;
  while (in >> kind >> name) {
    if (kind == "COUNT") {
      in >> e.count[name];
      continue;
    }
    double v = 0;
    in >> field >> v;
    (kind == "SUM" ? e.sum : e.first)[name + "." + field] = v;
  }
  return e;
}

// The same figures from the C++ reader's messages.
class Collector : public tn::flightlog::DfVisitor {
 public:
  Expected got;
  std::vector<std::uint64_t> offsets;  // of every message
  void OnDfMessage(const DfMessage& m) override {
    ++got.count[m.fmt->name];
    offsets.push_back(m.offset);
    for (int k = 0; k < m.fmt->n_fields; ++k) {
      const char c = m.fmt->format[k];
      if (c == 'n' || c == 'N' || c == 'Z' || c == 'a') continue;
      const std::string key = std::string(m.fmt->name) + "." + m.fmt->field[k];
      got.sum[key] += m.value[k];
      got.first.emplace(key, m.value[k]);
    }
  }
};

ReadReport ReadMessages(const std::string& path, Collector* c) {
  ReadReport report;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  EXPECT_NE(f, nullptr) << path;
  if (f == nullptr) return report;
  (void)tn::flightlog::ReadDataFlashMessages(f, *c, report);
  std::fclose(f);
  return report;
}

void ExpectSame(const Expected& want, const Expected& got) {
  EXPECT_EQ(got.count, want.count);
  ASSERT_EQ(got.sum.size(), want.sum.size());
  for (const auto& [key, v] : want.sum) {
    ASSERT_TRUE(got.sum.count(key)) << key;
    EXPECT_NEAR(got.sum.at(key), v, 1e-9 * std::max(1.0, std::fabs(v))) << key;
    EXPECT_NEAR(got.first.at(key), want.first.at(key), 1e-9 * std::max(1.0, std::fabs(want.first.at(key))))
        << key;
  }
}

std::string Bytes(const std::string& path) { return tn::test::ReadWholeFile(path); }

void Write(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// GIVEN the excerpt WHEN both readers decode it THEN every message type has the same count and every numeric
// field the same sum and first value (37 types, FMT included).
TEST(FlightLogDataFlash, ExcerptMatchesTheIndependentReader) {
  const Expected want = RunReference(kExcerpt);
  ASSERT_GT(want.count.size(), 30u);
  Collector c;
  const ReadReport r = ReadMessages(kExcerpt, &c);
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.format, tn::flightlog::Format::kDataFlashBinary);
  EXPECT_EQ(r.first_error, "");
  EXPECT_EQ(r.skipped_bytes, 0u);
  EXPECT_EQ(r.bytes, 200032u);
  ExpectSame(want, c.got);
}

TEST(FlightLogDataFlash, SharedLogMatchesTheIndependentReader) {
  if (!Exists(kShared)) GTEST_SKIP() << "no " << kShared << " (needs ../shared)";
  const Expected want = RunReference(kShared);
  Collector c;
  const ReadReport r = ReadMessages(kShared, &c);
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.messages, 91530u);
  EXPECT_EQ(want.count.at("IMU"), 11916);
  ExpectSame(want, c.got);
}

// The text form (written by the independent reader: FMT lines, then one line a message with the values as
// decoded) gives the same counts and values as the binary.
TEST(FlightLogDataFlash, TextLogDecodesAsTheBinary) {
  const std::string text = tn::test::TempPath("log171_head.log");
  const tn::test::ToolResult w =
      tn::test::RunCommand(kReference + " '" + kExcerpt + "' --text '" + text + "'");
  ASSERT_EQ(w.exit_code, 0) << w.err;
  const Expected want = RunReference(kExcerpt);
  Collector c;
  const ReadReport r = ReadMessages(text, &c);
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.format, tn::flightlog::Format::kDataFlashText);
  EXPECT_EQ(r.first_error, "");
  ExpectSame(want, c.got);
}

// Records, not only messages: the sink sees the same IMU/GPS/MAG/BARO/onboard records from both forms.
struct RecordCounter : tn::flightlog::FlightLogSink {
  std::map<std::string, long long> n;
  double imu_sum = 0, mag_sum = 0, baro_sum = 0, att_sum = 0;
  void OnImu(const tn::flightlog::ImuRecord& r) override {
    ++n["imu" + std::to_string(r.instance)];
    imu_sum += r.gyro_body_radps[0] + r.accel_body_mps2[2];
  }
  void OnGps(const tn::flightlog::GpsRecord& r) override { ++n["gps" + std::to_string(r.instance)]; }
  void OnMag(const tn::flightlog::MagRecord& r) override {
    ++n["mag" + std::to_string(r.instance)];
    if (r.instance == 0) mag_sum += r.field_body_ut[0];
  }
  void OnBaro(const tn::flightlog::BaroRecord& r) override {
    ++n["baro" + std::to_string(r.instance)];
    baro_sum += r.pressure_pa;
  }
  void OnOnboard(const tn::flightlog::OnboardRecord& r) override {
    ++n[r.source];
    if (std::isfinite(r.roll_rad)) att_sum += r.roll_rad;
  }
  void OnParam(double, const std::string&, double) override { ++n["param"]; }
};

TEST(FlightLogDataFlash, RecordsOfTextAndBinaryAgree) {
  const std::string text = tn::test::TempPath("log171_head_rec.log");
  ASSERT_EQ(tn::test::RunCommand(kReference + " '" + kExcerpt + "' --text '" + text + "'").exit_code, 0);
  RecordCounter a, b;
  ReadReport ra, rb;
  ASSERT_TRUE(tn::flightlog::ReadFlightLog(kExcerpt, a, ra)) << ra.first_error;
  ASSERT_TRUE(tn::flightlog::ReadFlightLog(text, b, rb)) << rb.first_error;
  EXPECT_EQ(a.n, b.n);
  const Expected want = RunReference(kExcerpt);
  // Instances: IMU, IMU2, IMU3 are instances 0, 1, 2; MAG..MAG3 likewise; BARO and BAR2.
  EXPECT_EQ(a.n["imu0"], want.count.at("IMU"));
  EXPECT_EQ(a.n["imu2"], want.count.at("IMU3"));
  EXPECT_EQ(a.n["mag1"], want.count.at("MAG2"));
  EXPECT_EQ(a.n["baro1"], want.count.at("BAR2"));
  EXPECT_EQ(a.n["EKF1"], want.count.at("EKF1"));
  EXPECT_EQ(a.n["param"], want.count.at("PARM"));
  // Units: MAG milligauss -> microtesla (x 0.1); EKF1 roll centidegrees -> radians.
  EXPECT_NEAR(a.mag_sum, 0.1 * want.sum.at("MAG.MagX"), 1e-6);
  EXPECT_NEAR(a.imu_sum,
              want.sum.at("IMU.GyrX") + want.sum.at("IMU.AccZ") + want.sum.at("IMU2.GyrX") +
                  want.sum.at("IMU2.AccZ") + want.sum.at("IMU3.GyrX") + want.sum.at("IMU3.AccZ"),
              1e-6);
  EXPECT_NEAR(a.imu_sum, b.imu_sum, 1e-9 * std::fabs(a.imu_sum));
  EXPECT_NEAR(a.baro_sum, b.baro_sum, 1e-6 * std::fabs(a.baro_sum));
  EXPECT_NEAR(a.att_sum, b.att_sum, 1e-9);
}

// ---- damaged logs
// ------------------------------------------------------------------------------------------ Offsets of the
// excerpt's messages by the independent layout (every message starts 0xA3 0x95).
std::vector<std::uint64_t> Offsets() {
  Collector c;
  (void)ReadMessages(kExcerpt, &c);
  return c.offsets;
}

TEST(FlightLogDataFlash, TruncatedLogReadsToTheCutAndNamesIt) {
  const std::string bytes = Bytes(kExcerpt);
  const std::vector<std::uint64_t> off = Offsets();
  const std::uint64_t cut_msg = off[off.size() / 2];
  const std::string path = tn::test::TempPath("truncated.bin");
  Write(path, bytes.substr(0, cut_msg + 7));  // 7 bytes into a message
  Collector c;
  const ReadReport r = ReadMessages(path, &c);
  EXPECT_TRUE(r.ok);
  EXPECT_TRUE(r.truncated);
  EXPECT_EQ(r.messages, off.size() / 2);
  EXPECT_EQ(r.first_error_offset, cut_msg);
  EXPECT_NE(r.first_error.find("byte " + std::to_string(cut_msg) + ": the file ends inside"),
            std::string::npos)
      << r.first_error;
}

// A text log cut inside its last line: the lines before it decode, the cut one does not (it may end inside a
// number), and the cut is named by the offset of that line.
TEST(FlightLogDataFlash, TruncatedTextLogDropsItsCutLine) {
  const std::string text = tn::test::TempPath("cut.log");
  ASSERT_EQ(tn::test::RunCommand(kReference + " '" + kExcerpt + "' --text '" + text + "'").exit_code, 0);
  const std::string whole = Bytes(text);
  const std::size_t last_line = whole.rfind('\n', whole.size() - 2) + 1;
  Write(text, whole.substr(0, last_line + 9));
  Collector c;
  const ReadReport r = ReadMessages(text, &c);
  EXPECT_TRUE(r.ok);
  EXPECT_TRUE(r.truncated);
  EXPECT_EQ(r.first_error_offset, last_line);
  EXPECT_EQ(r.messages, Offsets().size() - 1);
  EXPECT_NE(r.first_error.find("the file ends inside a line"), std::string::npos) << r.first_error;
}

TEST(FlightLogDataFlash, DamagedFmtIsCountedAndItsMessagesAreUnknown) {
  std::string bytes = Bytes(kExcerpt);
  // The FMT of IMU (type 131): its Format field starts 3 + 1 + 1 + 4 bytes into the message.
  std::size_t at = std::string::npos;
  for (std::size_t i = 0; i + 89 <= bytes.size(); ++i) {
    if (static_cast<unsigned char>(bytes[i]) == 0xA3 && static_cast<unsigned char>(bytes[i + 1]) == 0x95 &&
        static_cast<unsigned char>(bytes[i + 2]) == 128 && static_cast<unsigned char>(bytes[i + 3]) == 131) {
      at = i;
      break;
    }
  }
  ASSERT_NE(at, std::string::npos);
  bytes[at + 9] = '!';  // not a format character
  const std::string path = tn::test::TempPath("bad_fmt.bin");
  Write(path, bytes);
  Collector c;
  const ReadReport r = ReadMessages(path, &c);
  const Expected want = RunReference(kExcerpt);
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.bad_messages, 1u);
  EXPECT_EQ(r.first_error_offset, at);
  EXPECT_NE(r.first_error.find("damaged FMT (type 131)"), std::string::npos) << r.first_error;
  EXPECT_EQ(r.unknown_messages, static_cast<std::uint64_t>(want.count.at("IMU")));
  EXPECT_EQ(c.got.count.count("IMU"), 0u);
  EXPECT_EQ(c.got.count.at("IMU2"), want.count.at("IMU2"));  // the rest reads on
}

TEST(FlightLogDataFlash, UnknownTypeAndGarbageAreSkippedAndNamed) {
  const std::string bytes = Bytes(kExcerpt);
  const std::vector<std::uint64_t> off = Offsets();
  const std::uint64_t a = off[1000], b = off[3000];
  std::string garbage;
  for (int i = 0; i < 1000; ++i) garbage += static_cast<char>((i * 37 + 11) % 251);      // no 0xA3 0x95 in it
  const std::string unknown = std::string("\xA3\x95\xFA", 3) + std::string(20, '\x01');  // type 250: no FMT
  const std::string path = tn::test::TempPath("garbage.bin");
  Write(path, bytes.substr(0, a) + unknown + bytes.substr(a, b - a) + garbage + bytes.substr(b));
  Collector c;
  const ReadReport r = ReadMessages(path, &c);
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.messages, off.size());  // every real message still decoded
  EXPECT_EQ(r.unknown_messages, 1u);
  EXPECT_EQ(r.skipped_bytes, unknown.size() + garbage.size());
  EXPECT_EQ(r.first_error_offset, a);
  EXPECT_NE(r.first_error.find("message type 250 has no FMT definition"), std::string::npos) << r.first_error;
  ExpectSame(RunReference(kExcerpt), c.got);
}

TEST(FlightLogDataFlash, NotALogAndEmptyFileAreClearErrors) {
  const std::string junk = tn::test::TempPath("junk.bin");
  Write(junk, std::string(5000, 'x'));
  RecordCounter s;
  ReadReport r;
  EXPECT_FALSE(tn::flightlog::ReadFlightLog(junk, s, r));
  EXPECT_NE(r.first_error.find("is not a flight log"), std::string::npos) << r.first_error;
  const std::string heads = tn::test::TempPath("heads.bin");
  Write(heads, std::string("\xA3\x95\x07\xA3\x95", 5) + std::string(100, '\0'));
  EXPECT_FALSE(tn::flightlog::ReadFlightLog(heads, s, r));
  EXPECT_EQ(r.first_error_offset, 0u);
  EXPECT_NE(r.first_error.find("byte 0: message type 7 has no FMT definition"), std::string::npos)
      << r.first_error;
  EXPECT_FALSE(tn::flightlog::ReadFlightLog(tn::test::TempPath("missing.bin"), s, r));
  EXPECT_NE(r.first_error.find("cannot open"), std::string::npos);
  const std::string ulog = tn::test::TempPath("x.ulg");
  Write(ulog, std::string("ULog\x01\x12\x35\x01", 8) + std::string(100, '\0'));
  // A ULog header followed by zeros goes to the ULog reader, which reads the header and names the damage
  // after it.
  static_cast<void>(tn::flightlog::ReadFlightLog(ulog, s, r));
  EXPECT_EQ(r.format, tn::flightlog::Format::kULog);
  EXPECT_EQ(r.messages, 0u);
  EXPECT_FALSE(r.first_error.empty());
}

TEST(FlightLogDataFlash, DetectFormat) {
  const unsigned char bin[] = {0xA3, 0x95, 0x80};
  const unsigned char text[] = "FMT, 128, 89";
  const unsigned char ulog[] = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x35, 0x01};
  EXPECT_EQ(tn::flightlog::DetectFormat(bin, 3), tn::flightlog::Format::kDataFlashBinary);
  EXPECT_EQ(tn::flightlog::DetectFormat(text, 12), tn::flightlog::Format::kDataFlashText);
  EXPECT_EQ(tn::flightlog::DetectFormat(ulog, 8), tn::flightlog::Format::kULog);
  EXPECT_EQ(tn::flightlog::DetectFormat(bin, 1), tn::flightlog::Format::kUnknown);
  EXPECT_EQ(tn::flightlog::DetectFormat(ulog, 6), tn::flightlog::Format::kUnknown);
}

// A log without IMU messages cannot be imported (the error says so); one without a GPS fix imports with an
// empty gnss.txt (the excerpt ends before the first fix).
TEST(FlightLogDataFlash, ImportWithoutImuOrGps) {
  std::string bytes = Bytes(kExcerpt);
  std::string no_imu;
  const std::vector<std::uint64_t> off = Offsets();
  Collector c;
  (void)ReadMessages(kExcerpt, &c);
  for (std::size_t k = 0; k < off.size(); ++k) {
    const std::uint64_t end = k + 1 < off.size() ? off[k + 1] : bytes.size();
    const unsigned char type = static_cast<unsigned char>(bytes[off[k] + 2]);
    if (type == 131 || type == 135 || type == 149) continue;  // IMU, IMU2, IMU3
    no_imu += bytes.substr(off[k], end - off[k]);
  }
  const std::string path = tn::test::TempPath("no_imu.bin");
  Write(path, no_imu);
  tn::flightlog::ImportResult res;
  std::string err;
  EXPECT_FALSE(tn::flightlog::ImportFlightLog(path, tn::test::TempPath("no_imu_out"), {}, &res, &err));
  EXPECT_NE(err.find("holds no IMU records"), std::string::npos) << err;
  ASSERT_TRUE(tn::flightlog::ImportFlightLog(kExcerpt, tn::test::TempPath("head_out"), {}, &res, &err))
      << err;
  EXPECT_EQ(res.gnss_rows, 0u);
  EXPECT_GT(res.imu_rows, 700u);
  tn::flightlog::ImportOptions bad;
  bad.imu = 5;
  EXPECT_FALSE(tn::flightlog::ImportFlightLog(kExcerpt, tn::test::TempPath("head_out2"), bad, &res, &err));
  EXPECT_EQ(err, "--imu 5: the log has IMU instances 0 1 2");
}

}  // namespace
