// STATUS shows every fault counter: the tasks' hook errors, the array decoder's and the
// mechanization's rejections, the feed's failed reads and the console UART's receive losses by kind. The
// expected numbers are the faults the test doubles inject, counted by the doubles themselves.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <regex>
#include <string>

#include "firmware/app/app.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/nav/stationary_feed.hpp"
#include "firmware/app/ram_storage.hpp"
#include "tests/support/app_rig.hpp"

namespace {

// The stationary unit, but every 10th inertial frame carries a NaN gyro reading (no usable sample: the
// decoder must reject it), and every 4th magnetometer read fails (counted as a read error, as the board feed
// does).
class FaultyFeed final : public tn::app::nav::SensorFeed {
 public:
  std::uint32_t nan_frames = 0, failed_reads = 0;

  tn::app::nav::FeedConfig Config() const override { return inner_.Config(); }
  bool ReadInertial(std::uint64_t now_us, tn::app::nav::InertialFrame& out) override {
    if (!inner_.ReadInertial(now_us, out)) return false;
    if (++inertial_ % 10 == 0) {
      out.gyro_radps[1] = std::numeric_limits<float>::quiet_NaN();
      ++nan_frames;
    }
    return true;
  }
  bool ReadMag(std::uint64_t now_us, tn::app::nav::MagFrame& out) override {
    if (!inner_.ReadMag(now_us, out)) return false;
    if (++mag_ % 4 == 0) {
      ++failed_reads;
      return false;
    }
    return true;
  }
  std::size_t ReadNmea(std::uint64_t now_us, char* line, std::size_t cap, std::uint64_t& t_us) override {
    return inner_.ReadNmea(now_us, line, cap, t_us);
  }
  bool ReadAir(std::uint64_t now_us, tn::app::nav::AirFrame& out) override {
    return inner_.ReadAir(now_us, out);
  }
  bool ReadHumidity(std::uint64_t now_us, tn::app::nav::HumidityFrame& out) override {
    return inner_.ReadHumidity(now_us, out);
  }
  bool ReadImuTemp(std::uint64_t now_us, float& temp_c) override {
    return inner_.ReadImuTemp(now_us, temp_c);
  }
  std::uint32_t ReadErrors() const override { return failed_reads; }

 private:
  tn::app::nav::StationaryFeed inner_;
  std::uint32_t inertial_ = 0, mag_ = 0;
};

// The shared App rig (tests/support/app_rig.hpp: stepped clock, capturing UART with receive-error counters).
struct Rig : tn::test::AppRig<1024> {
  std::string Status() { return Execute("STATUS"); }
};

std::uint32_t Field(const std::string& out, const std::string& name) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex(" " + name + " (\\d+)"))) return 0xFFFFFFFFu;
  return static_cast<std::uint32_t>(std::stoul(m[1]));
}

TEST(StatusFaults, EveryCounterIsShown) {
  Rig r;
  FaultyFeed feed;
  tn::app::nav::NavSystem nav(feed);
  ASSERT_EQ(nav.Install(r.app), tn::app::Status::kOk);
  r.app.Start();
  r.uart.rx_errors.overruns = 3;
  r.uart.rx_errors.line_errors = 2;
  r.uart.rx_errors.ring_dropped = 7;
  r.RunTo(2000000);
  const std::string out = r.Status();
  ASSERT_GT(feed.nan_frames, 30u);  // 200 Hz for 2 s, one in ten
  ASSERT_GT(feed.failed_reads, 10u);
  EXPECT_EQ(Field(out, "decode_errors"), feed.nan_frames) << out;
  EXPECT_EQ(Field(out, "task_errors"), r.app.data().task_errors) << out;
  EXPECT_GE(Field(out, "task_errors"), feed.nan_frames) << out;  // each rejected decode is a task error
  EXPECT_EQ(Field(out, "mech_errors"), nav.state().mech_errors) << out;
  EXPECT_EQ(Field(out, "feed_read_errors"), feed.failed_reads) << out;
  EXPECT_EQ(Field(out, "console_rx_overruns"), 3u) << out;
  EXPECT_EQ(Field(out, "console_rx_line_errors"), 2u) << out;
  EXPECT_EQ(Field(out, "console_rx_dropped"), 7u) << out;
}

TEST(StatusFaults, WithoutNavigationTheNavCountersAreDashes) {
  Rig r;
  r.app.Start();
  r.uart.rx_errors.ring_dropped = 1;
  r.RunTo(100000);
  const std::string out = r.Status();
  EXPECT_NE(
      out.find("faults task_errors 0 decode_errors - mech_errors - feed_read_errors - console_rx_overruns 0 "
               "console_rx_line_errors 0 console_rx_dropped 1\r\n"),
      std::string::npos)
      << out;
}

}  // namespace
