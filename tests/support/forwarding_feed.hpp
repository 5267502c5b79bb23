// A SensorFeed that passes every read to a StationaryFeed (firmware/app/nav/stationary_feed.hpp): a test
// derives from it and overrides the one stream it changes (turned or stuck readings, failed reads).
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/app/nav/sensor_feed.hpp"
#include "firmware/app/nav/stationary_feed.hpp"

namespace tn::test {

class ForwardingFeed : public app::nav::SensorFeed {
 public:
  app::nav::FeedConfig Config() const override { return inner_.Config(); }
  bool ReadInertial(std::uint64_t now_us, app::nav::InertialFrame& out) override {
    return inner_.ReadInertial(now_us, out);
  }
  bool ReadMag(std::uint64_t now_us, app::nav::MagFrame& out) override { return inner_.ReadMag(now_us, out); }
  std::size_t ReadNmea(std::uint64_t now_us, char* line, std::size_t cap, std::uint64_t& t_us) override {
    return inner_.ReadNmea(now_us, line, cap, t_us);
  }
  bool ReadAir(std::uint64_t now_us, app::nav::AirFrame& out) override { return inner_.ReadAir(now_us, out); }
  bool ReadHumidity(std::uint64_t now_us, app::nav::HumidityFrame& out) override {
    return inner_.ReadHumidity(now_us, out);
  }
  bool ReadImuTemp(std::uint64_t now_us, float& temp_c) override {
    return inner_.ReadImuTemp(now_us, temp_c);
  }

 protected:
  app::nav::StationaryFeed inner_;
};

}  // namespace tn::test
