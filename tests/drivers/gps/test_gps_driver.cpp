// GPS driver (drivers/gps) against a protocol-level model of the Parallax PMB-648 (SiRF III): the model
// streams a real capture at the configured baud with 10 bits per byte (8N1) and a quiet gap between reporting
// cycles, garbles bytes when the UART's rate differs from its own (framing errors, as a real USART would
// see), and checks every byte the driver writes against the SiRF NMEA Reference Manual ($PSRF100 Set Serial
// Port: fields, checksum).
#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "drivers/gps/gps.hpp"
#include "tests/drivers/nmea/test_nmea_gpsd_reference.hpp"

namespace gps = tn::drivers::gps;
namespace nmea = tn::drivers::nmea;
using tn::drivers::Status;
namespace fs = std::filesystem;

namespace {

class SimClock : public tn::drivers::Clock {
 public:
  void Advance(std::uint64_t us) { t_ += us; }

 private:
  std::uint64_t DoNowUs() const override { return t_; }
  void DoDelayUs(std::uint32_t us) override { t_ += us; }
  std::uint64_t t_ = 1000;
};

// Independent NMEA checksum for the model (XOR of the characters between '$' and '*').
unsigned Xor(const std::string& s) {
  unsigned x = 0;
  for (char c : s) x ^= static_cast<unsigned char>(c);
  return x;
}

class Pmb648Model : public tn::drivers::Uart {
 public:
  Pmb648Model(SimClock& clock, const std::string& capture, std::uint32_t power_up_baud = 4800)
      : clock_(clock), model_baud_(power_up_baud) {
    // Lines of the capture ('#' comments are not receiver output); a 400 ms gap before each new cycle.
    std::string line;
    std::istringstream in(capture);
    long last_tod = -1;
    while (std::getline(in, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.empty() || line[0] == '#') continue;
      const long tod = TimeOf(line);
      bool gap = tod >= 0 && tod != last_tod;
      if (tod >= 0) last_tod = tod;
      lines_.push_back({line + "\r\n", gap});
    }
    next_us_ = clock_.NowUs() + 200000;
  }

  std::vector<std::string> violations;
  std::vector<std::uint32_t> baud_history;
  std::uint32_t uart_baud = 0;
  bool silent = false;
  std::size_t corrupt_every = 0;  // >0: flip a bit in every n-th line (a noisy cable)
  std::uint32_t ModelBaud() const { return model_baud_; }
  std::size_t LinesSent() const { return line_idx_; }
  bool Done() const { return line_idx_ >= lines_.size(); }

 private:
  struct Line {
    std::string text;
    bool gap_before;
  };

  static long TimeOf(const std::string& l) {
    if (l.size() < 7 || l[0] != '$') return -1;
    const std::string type = l.substr(3, 3);
    std::vector<std::string> f;
    std::string item;
    std::istringstream ss(l.substr(0, l.find('*')));
    while (std::getline(ss, item, ',')) f.push_back(item);
    std::string t;
    if ((type == "GGA" || type == "RMC") && f.size() > 1) t = f[1];
    if (type == "GLL" && f.size() > 5) t = f[5];
    if (t.size() < 6) return -1;
    return std::stol(t.substr(0, 6));
  }

  void Produce() {
    const std::uint64_t now = clock_.NowUs();
    const std::uint64_t byte_us = 10000000ull / model_baud_;  // 8N1: 10 bit times per byte
    while (!silent && line_idx_ < lines_.size() && next_us_ <= now) {
      const Line& l = lines_[line_idx_];
      if (char_idx_ == 0 && l.gap_before && !gap_done_) {
        next_us_ += 400000;
        gap_done_ = true;
        continue;
      }
      std::uint8_t b = static_cast<std::uint8_t>(l.text[char_idx_]);
      if (corrupt_every && line_idx_ % corrupt_every == 1 && char_idx_ == 10) b ^= 0x04;
      if (uart_baud != model_baud_) {
        // A receiver at another rate: the USART samples wrong bits and flags framing errors.
        b = static_cast<std::uint8_t>(b * 7u + 0x35u);
        ++framing_errors_;
      }
      if (rx_.size() < 1024) {
        rx_.push_back(b);
      } else {
        ++framing_errors_;  // ring-buffer overflow
      }
      next_us_ += byte_us;
      if (++char_idx_ >= l.text.size()) {
        char_idx_ = 0;
        ++line_idx_;
        gap_done_ = false;
      }
    }
  }

  std::size_t DoRead(std::uint8_t* out, std::size_t max_len) override {
    Produce();
    std::size_t n = 0;
    while (n < max_len && !rx_.empty()) {
      out[n++] = rx_.front();
      rx_.pop_front();
    }
    return n;
  }

  std::size_t DoWrite(const std::uint8_t* data, std::size_t len) override {
    for (std::size_t i = 0; i < len; ++i) {
      tx_ += static_cast<char>(data[i]);
      if (tx_.size() >= 2 && tx_.compare(tx_.size() - 2, 2, "\r\n") == 0) {
        Command(tx_.substr(0, tx_.size() - 2));
        tx_.clear();
      }
    }
    return len;
  }

  void Command(const std::string& cmd) {
    // SiRF NMEA Reference Manual 2.2, "100 - SetSerialPort":
    // $PSRF100,<protocol>,<baud>,<data>,<stop>,<parity>*CS
    if (uart_baud != model_baud_) {
      violations.push_back("command sent at " + std::to_string(uart_baud) + " while receiver at " +
                           std::to_string(model_baud_) + ": " + cmd);
      return;
    }
    const auto star = cmd.find('*');
    if (cmd.empty() || cmd[0] != '$' || star == std::string::npos || star + 3 != cmd.size()) {
      violations.push_back("malformed: " + cmd);
      return;
    }
    char hex[3];
    std::snprintf(hex, sizeof hex, "%02X", Xor(cmd.substr(1, star - 1)));
    if (cmd.substr(star + 1) != hex) violations.push_back("bad checksum: " + cmd);
    std::vector<std::string> f;
    std::string item;
    std::istringstream ss(cmd.substr(1, star - 1));
    while (std::getline(ss, item, ',')) f.push_back(item);
    if (f.size() != 6 || f[0] != "PSRF100" || f[1] != "1" || f[3] != "8" || f[4] != "1" || f[5] != "0") {
      violations.push_back("unexpected command: " + cmd);
      return;
    }
    const std::uint32_t b = static_cast<std::uint32_t>(std::stoul(f[2]));
    if (b != 4800 && b != 9600 && b != 19200 && b != 38400 && b != 57600) {
      violations.push_back("unsupported rate: " + cmd);
      return;
    }
    // The receiver finishes the sentence in progress, then switches.
    model_baud_ = b;
  }

  Status DoSetBaud(std::uint32_t baud) override {
    // STM32F405 USART at 42 MHz makes every standard rate; the model accepts standard rates only.
    static constexpr std::uint32_t kRates[] = {1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200};
    if (std::find(std::begin(kRates), std::end(kRates), baud) == std::end(kRates))
      return Status::kInvalidArgument;
    uart_baud = baud;
    baud_history.push_back(baud);
    return Status::kOk;
  }

  std::uint32_t DoErrorCount() const override { return framing_errors_; }

  SimClock& clock_;
  std::uint32_t model_baud_;
  std::vector<Line> lines_;
  std::size_t line_idx_ = 0, char_idx_ = 0;
  bool gap_done_ = false;
  std::uint64_t next_us_ = 0;
  std::deque<std::uint8_t> rx_;
  std::string tx_;
  std::uint32_t framing_errors_ = 0;
};

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

const fs::path kData = fs::path(TETRANAV_TEST_DATA_DIR) / "nmea";

tn_test::RefFix ToRef(const nmea::Fix& f) {
  tn_test::RefFix r;
  r.has_time = f.time.valid;
  r.tod_ms = static_cast<long>(f.time.ms);
  r.mode = static_cast<int>(f.mode);
  r.has_pos = f.has_position;
  r.lat = f.lat_deg;
  r.lon = f.lon_deg;
  r.has_alt = f.has_alt;
  r.alt = static_cast<double>(f.alt_msl_m);
  r.has_speed = f.has_speed;
  r.speed = static_cast<double>(f.speed_mps);
  r.has_track = f.has_track;
  r.track = static_cast<double>(f.track_deg);
  return r;
}

// Runs the driver until the model has sent everything, polling every 20 ms; returns the fixes.
std::vector<tn_test::RefFix> RunToEnd(gps::Gps& driver, Pmb648Model& model, SimClock& clock,
                                      std::vector<gps::Health>* health = nullptr) {
  std::vector<tn_test::RefFix> fixes;
  for (int step = 0; step < 200000; ++step) {
    clock.Advance(20000);
    const std::size_t n = driver.Poll();
    EXPECT_LE(n, 1u);
    nmea::Fix f;
    if (n > 0 && driver.LatestFix(f)) fixes.push_back(ToRef(f));
    if (health && step % 50 == 0) health->push_back(driver.CheckHealth());
    if (model.Done() && step > 0 && clock.NowUs() > 0 && n == 0 && driver.GetCounters().lines > 0) {
      // One more quiet gap closes the last cycle.
      clock.Advance(500000);
      if (driver.Poll() > 0 && driver.LatestFix(f)) fixes.push_back(ToRef(f));
      break;
    }
  }
  return fixes;
}

}  // namespace

TEST(GpsDriver, SetSerialPortCommandMatchesSirfManual) {
  // Example from the SiRF NMEA Reference Manual: $PSRF100,1,9600,8,1,0*0D
  char buf[40];
  const std::size_t n = gps::FormatSetSerialPort(9600, buf, sizeof buf);
  EXPECT_EQ(std::string(buf, n), "$PSRF100,1,9600,8,1,0*0D\r\n");
  EXPECT_EQ(gps::FormatSetSerialPort(1234, buf, sizeof buf), 0u);
  EXPECT_EQ(gps::FormatSetSerialPort(9600, buf, 10), 0u);
}

TEST(GpsDriver, SirfCaptureAt4800ReproducesGpsdFixes) {
  // BU-353S4 is a SiRF (Star IV) receiver, the PMB-648's family; the default 4800 baud, no command sent.
  SimClock clock;
  const fs::path log = kData / "bu353s4.log";
  Pmb648Model model(clock, ReadAll(log));
  gps::Gps driver(model, clock);
  ASSERT_EQ(driver.Init(), Status::kOk);
  EXPECT_EQ(model.baud_history, std::vector<std::uint32_t>{4800});
  std::vector<gps::Health> health;
  const auto fixes = RunToEnd(driver, model, clock, &health);
  EXPECT_TRUE(model.violations.empty());
  const auto c = tn_test::CompareWithGpsd(tn_test::LoadGpsdTpvs(log.string() + ".chk"), fixes,
                                          tn_test::CyclesWithReceiverSpeed(log.string()));
  for (const auto& e : c.errors) ADD_FAILURE() << e;
  EXPECT_EQ(c.matched_cycles, c.gpsd_cycles);
  EXPECT_EQ(c.gpsd_cycles, 25);
  EXPECT_EQ(driver.GetCounters().rejected, 0u);
  // Healthy while the capture streams (after the first fix).
  ASSERT_GT(health.size(), 4u);
  for (std::size_t i = 2; i + 1 < health.size(); ++i) EXPECT_EQ(health[i], gps::Health::kOk) << i;
  // Then the receiver goes silent.
  clock.Advance(3000000);
  driver.Poll();
  EXPECT_EQ(driver.CheckHealth(), gps::Health::kNoData);
}

TEST(GpsDriver, EveryCaptureThroughTheUartReproducesGpsd) {
  for (const auto& e : fs::recursive_directory_iterator(kData)) {
    if (e.path().extension() != ".log" || !fs::exists(e.path().string() + ".chk")) continue;
    SCOPED_TRACE(e.path().filename().string());
    SimClock clock;
    Pmb648Model model(clock, ReadAll(e.path()));
    gps::Gps driver(model, clock);
    ASSERT_EQ(driver.Init(), Status::kOk);
    const auto fixes = RunToEnd(driver, model, clock);
    const auto c = tn_test::CompareWithGpsd(tn_test::LoadGpsdTpvs(e.path().string() + ".chk"), fixes,
                                            tn_test::CyclesWithReceiverSpeed(e.path().string()));
    for (const auto& err : c.errors) ADD_FAILURE() << err;
    EXPECT_EQ(c.matched_cycles, c.gpsd_cycles);
  }
}

TEST(GpsDriver, Switches9600WithPsrf100ThenRuns) {
  SimClock clock;
  const fs::path log = kData / "bu353s4.log";
  Pmb648Model model(clock, ReadAll(log));
  gps::Params p;
  p.baud = 9600;
  gps::Gps driver(model, clock, p);
  ASSERT_EQ(driver.Init(), Status::kOk);
  EXPECT_TRUE(model.violations.empty()) << model.violations.front();
  EXPECT_EQ(model.ModelBaud(), 9600u);
  EXPECT_EQ(model.baud_history, (std::vector<std::uint32_t>{4800, 9600}));
  const auto fixes = RunToEnd(driver, model, clock);
  const auto c = tn_test::CompareWithGpsd(tn_test::LoadGpsdTpvs(log.string() + ".chk"), fixes,
                                          tn_test::CyclesWithReceiverSpeed(log.string()));
  for (const auto& e : c.errors) ADD_FAILURE() << e;
  EXPECT_EQ(c.matched_cycles, c.gpsd_cycles);
}

TEST(GpsDriver, UnsupportedBaudIsRejectedBeforeAnyTransaction) {
  SimClock clock;
  Pmb648Model model(clock, ReadAll(kData / "bu353s4.log"));
  gps::Params p;
  p.baud = 12345;
  gps::Gps driver(model, clock, p);
  EXPECT_EQ(driver.Init(), Status::kInvalidArgument);
  EXPECT_TRUE(model.baud_history.empty());
  EXPECT_EQ(driver.CheckHealth(), gps::Health::kNotStarted);
  EXPECT_EQ(driver.Poll(), 0u);
}

TEST(GpsDriver, SilentReceiverTimesOutAtInit) {
  SimClock clock;
  Pmb648Model model(clock, ReadAll(kData / "bu353s4.log"));
  model.silent = true;
  gps::Gps driver(model, clock);
  const std::uint64_t t0 = clock.NowUs();
  EXPECT_EQ(driver.Init(), Status::kTimeout);
  EXPECT_GE(clock.NowUs() - t0, 2500000u);
  EXPECT_LE(clock.NowUs() - t0, 2600000u);  // bounded: never a hang
}

TEST(GpsDriver, WrongBaudGivesCorruptOrTimeoutAndUartErrors) {
  // The receiver was left at 9600 but the driver expects 4800: only garbage arrives.
  SimClock clock;
  Pmb648Model model(clock, ReadAll(kData / "bu353s4.log"), 9600);
  gps::Gps driver(model, clock);
  const Status s = driver.Init();
  EXPECT_TRUE(s == Status::kCorrupt || s == Status::kTimeout) << tn::drivers::ToString(s);
  EXPECT_GT(model.ErrorCount(), 0u);
  EXPECT_EQ(driver.GetCounters().decoded, 0u);
}

TEST(GpsDriver, NoisyLinkReportsChecksumErrorRate) {
  SimClock clock;
  Pmb648Model model(clock, ReadAll(kData / "bu353s4.log"));
  model.corrupt_every = 2;  // half the lines have one flipped bit
  gps::Gps driver(model, clock);
  ASSERT_EQ(driver.Init(), Status::kOk);
  std::vector<gps::Health> health;
  RunToEnd(driver, model, clock, &health);
  EXPECT_GT(driver.GetCounters().rejected_by_reason[static_cast<int>(nmea::ParseError::kBadChecksum)], 20u);
  EXPECT_NEAR(driver.ChecksumErrorRate(), 0.5f, 0.15f);
  EXPECT_NE(std::find(health.begin(), health.end(), gps::Health::kChecksumErrors), health.end());
}

TEST(GpsDriver, NoFixReportedWhileReceiverSearches) {
  // Motorola T805 capture starts with 7 s of "no fix" (GGA quality 0, RMC V).
  SimClock clock;
  const std::string all = ReadAll(kData / "motorola-t805.log");
  std::string searching;
  std::istringstream in(all);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find(",V,") != std::string::npos || line.find(",0,00,") != std::string::npos)
      searching += line + "\n";
  }
  Pmb648Model model(clock, searching);
  gps::Gps driver(model, clock);
  ASSERT_EQ(driver.Init(), Status::kOk);
  bool no_fix = false;
  for (int i = 0; i < 400 && !model.Done(); ++i) {
    clock.Advance(20000);
    driver.Poll();
    if (driver.CheckHealth() == gps::Health::kNoFix) no_fix = true;
    nmea::Fix f;
    if (driver.LatestFix(f)) {
      EXPECT_EQ(f.mode, nmea::FixMode::kNoFix);
    }
  }
  EXPECT_TRUE(no_fix);
}

TEST(GpsDriver, PollIsBoundedPerCall) {
  SimClock clock;
  Pmb648Model model(clock, ReadAll(kData / "neo-m8n.log"));
  gps::Params p;
  p.max_bytes_per_poll = 100;
  gps::Gps driver(model, clock, p);
  ASSERT_EQ(driver.Init(), Status::kOk);
  const std::uint32_t before = driver.GetCounters().bytes;
  clock.Advance(5000000);  // 5 s of data piled up in the ring buffer
  driver.Poll();
  EXPECT_LE(driver.GetCounters().bytes - before, 100u);
}

TEST(GpsDriver, VelocityNeFromSpeedAndTrack) {
  // Closed form: track measured clockwise from true north, so 0 deg = +N, 90 deg = +E, 225 deg = -N -E.
  nmea::Fix f;
  f.mode = nmea::FixMode::k3d;
  f.has_speed = f.has_track = true;
  f.speed_mps = 10.0f;
  const struct {
    float track_deg, vn, ve;
  } cases[] = {{0.0f, 10.0f, 0.0f},
               {90.0f, 0.0f, 10.0f},
               {180.0f, -10.0f, 0.0f},
               {225.0f, -7.0710678f, -7.0710678f},
               {359.0f, 9.9984770f, -0.1745241f}};
  for (const auto& c : cases) {
    f.track_deg = c.track_deg;
    float vn = 0, ve = 0;
    ASSERT_TRUE(gps::VelocityNe(f, vn, ve));
    EXPECT_NEAR(vn, c.vn, 2e-5f) << c.track_deg;
    EXPECT_NEAR(ve, c.ve, 2e-5f) << c.track_deg;
  }
  float vn = 123, ve = 456;
  f.has_track = false;
  EXPECT_FALSE(gps::VelocityNe(f, vn, ve));
  f.has_track = true;
  f.mode = nmea::FixMode::kNoFix;
  EXPECT_FALSE(gps::VelocityNe(f, vn, ve));
  EXPECT_EQ(vn, 123);
  EXPECT_EQ(ve, 456);
}
