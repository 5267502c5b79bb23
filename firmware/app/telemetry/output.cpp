#include "firmware/app/telemetry/output.hpp"

#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/nav/nav_system.hpp"
#include "firmware/app/scheduler.hpp"
#include "firmware/app/telemetry/mavlink_writer.hpp"
#include "firmware/app/telemetry/nmea_writer.hpp"
#include "firmware/app/telemetry/solution.hpp"
#include "firmware/app/unit_context.hpp"

namespace tn::app::telemetry {
namespace {

constexpr std::uint32_t kSettingsMagic = 0x534F4E54u;  // "TNOS"
constexpr std::uint8_t kSettingsVersion = 1;
static_assert(kSettingsBytes == calibration::kTailBlockBytes, "the output settings are one tail block");

using Runtime = OutputRuntime;

// The unit's output, loading the stored settings on first use.
Runtime& Bind(UnitContext& unit) {
  Runtime& rt = unit.telemetry;
  if (!rt.loaded) {
    rt.loaded = true;
    std::uint8_t block[calibration::kTailBlockBytes];
    OutputSettings stored;
    if (calibration::LoadTailBlock(unit, kSettingsMagic, block) == Status::kOk &&
        DecodeSettings(block, sizeof block, stored)) {
      static_cast<void>(rt.output.Configure(stored, unit.platform.clock.NowUs()));
    }
  }
  return rt;
}

Solution Current(UnitContext& unit) {
  const nav::NavSystem* nav = unit.nav;
  return FromNavState(nav != nullptr ? nav->state() : nav::NavState{});
}

// Next release on the grid of `period_us` after `now_us`.
std::uint64_t NextOnGrid(std::uint64_t now_us, std::uint64_t period_us) {
  return (now_us / period_us + 1) * period_us;
}

bool Due(std::uint64_t& next_us, std::uint64_t now_us, std::uint32_t rate_hz) {
  if (rate_hz == 0 || now_us < next_us) return false;
  const std::uint64_t period = 1000000u / rate_hz;
  next_us += period;
  if (next_us <= now_us) next_us = NextOnGrid(now_us, period);  // fell behind: skip, never burst
  return true;
}

std::uint32_t Min(std::uint32_t a, std::uint32_t b) { return a < b ? a : b; }

}  // namespace

const char* ToString(Profile p) {
  switch (p) {
    case Profile::kNmea:
      return "NMEA";
    case Profile::kMavlink:
      return "MAVLINK";
    case Profile::kOff:
      break;
  }
  return "OFF";
}

Status Validate(const OutputSettings& s) {
  switch (s.profile) {
    case Profile::kOff:
      return s.rate_hz == 0 ? Status::kOk : Status::kInvalidArgument;
    case Profile::kNmea:
      return s.rate_hz >= 1 && s.rate_hz <= kMaxNmeaHz ? Status::kOk : Status::kInvalidArgument;
    case Profile::kMavlink:
      return s.rate_hz >= 1 && s.rate_hz <= kMaxMavlinkHz ? Status::kOk : Status::kInvalidArgument;
  }
  return Status::kInvalidArgument;
}

bool EncodeSettings(const OutputSettings& s, std::uint8_t* out, std::size_t cap) {
  if (out == nullptr || cap < kSettingsBytes || Validate(s) != Status::kOk) return false;
  for (int i = 0; i < 4; ++i) out[i] = static_cast<std::uint8_t>(kSettingsMagic >> (8 * i));
  out[4] = kSettingsVersion;
  out[5] = static_cast<std::uint8_t>(s.profile);
  out[6] = static_cast<std::uint8_t>(s.rate_hz);
  out[7] = static_cast<std::uint8_t>(s.rate_hz >> 8);
  return true;
}

bool DecodeSettings(const std::uint8_t* data, std::size_t len, OutputSettings& out) {
  if (data == nullptr || len < kSettingsBytes) return false;
  std::uint32_t magic = 0;
  for (int i = 0; i < 4; ++i) magic |= static_cast<std::uint32_t>(data[i]) << (8 * i);
  if (magic != kSettingsMagic || data[4] != kSettingsVersion || data[5] > 2) return false;
  OutputSettings s;
  s.profile = static_cast<Profile>(data[5]);
  s.rate_hz = static_cast<std::uint32_t>(data[6] | (data[7] << 8));
  if (Validate(s) != Status::kOk) return false;
  out = s;
  return true;
}

Status Output::Configure(const OutputSettings& s, std::uint64_t now_us) {
  if (Validate(s) != Status::kOk) return Status::kInvalidArgument;
  settings_ = s;
  next_nmea_us_ = now_us;
  for (std::uint64_t& t : next_mav_us_) t = now_us;
  return Status::kOk;
}

Status Output::ConfigureAndStore(UnitContext& unit, const OutputSettings& s) {
  std::uint8_t block[kSettingsBytes];
  if (!EncodeSettings(s, block, sizeof block)) return Status::kInvalidArgument;
  const Status st = Configure(s, unit.platform.clock.NowUs());
  if (st != Status::kOk) return st;
  return calibration::SaveTailBlock(unit, block);
}

bool Output::Queue(const std::uint8_t* data, std::size_t len) {
  if (data == nullptr || len == 0) return false;
  if (queue_.Free() < len) {
    ++counters_.dropped_messages;
    counters_.dropped_bytes += static_cast<std::uint32_t>(len);
    return false;
  }
  static_cast<void>(queue_.Push(data, len));
  ++counters_.messages;
  return true;
}

void Output::Drain(drivers::Uart& port) {
  for (int guard = 0; guard < 64; ++guard) {  // bounded: 64 x 64 B = the whole queue and more
    if (pending_off_ == pending_len_) {
      pending_len_ = queue_.Pop(pending_, sizeof pending_);
      pending_off_ = 0;
      if (pending_len_ == 0) return;
    }
    const std::size_t n = port.Write(pending_ + pending_off_, pending_len_ - pending_off_);
    pending_off_ += n;
    counters_.sent_bytes += n;
    if (pending_off_ < pending_len_) return;  // the port is full for now
  }
}

void Output::StepNmea(UnitContext& unit, std::uint64_t now_us) {
  if (!Due(next_nmea_us_, now_us, settings_.rate_hz)) return;
  const Solution s = Current(unit);
  using Writer = std::size_t (*)(const Solution&, char*, std::size_t);
  static constexpr Writer kWriters[] = {
      &nmea::Gga, &nmea::Rmc, &nmea::Vtg, &nmea::Zda, &nmea::Hdt,
      &nmea::Hdg, &nmea::Xdr, &nmea::Pov, &nmea::Mwv};  // MWV: only with AIR FUSION
  char line[nmea::kMaxSentence];
  for (Writer w : kWriters) {
    const std::size_t n = w(s, line, sizeof line);
    if (n > 0) Queue(reinterpret_cast<const std::uint8_t*>(line), n);
  }
}

void Output::StepMavlink(UnitContext& unit, std::uint64_t now_us) {
  // Groups: 0 HEARTBEAT + SYS_STATUS at 1 Hz; 1 ATTITUDE + ATTITUDE_QUATERNION and 2 HIGHRES_IMU at the rate;
  // 3 VFR_HUD + GLOBAL_POSITION_INT at up to 10 Hz; 4 GPS_RAW_INT + SCALED_PRESSURE (+ WIND_COV with AIR
  // FUSION) at up to 5 Hz.
  const std::uint32_t r = settings_.rate_hz;
  const std::uint32_t rates[kMavGroups] = {1, r, r, Min(r, 10), Min(r, 5)};
  bool due[kMavGroups];
  bool any = false;
  for (std::size_t g = 0; g < kMavGroups; ++g) {
    due[g] = Due(next_mav_us_[g], now_us, rates[g]);
    any = any || due[g];
  }
  if (!any) return;
  const Solution s = Current(unit);
  std::uint8_t frame[mavlink::kMaxFrame];
  const auto send = [&](std::size_t n) {
    if (n > 0) {
      Queue(frame, n);
      ++mav_seq_;  // a dropped frame still advances the sequence, so the receiver sees the loss
    }
  };
  if (due[0]) {
    mavlink::UnitStatus u;
    u.load_permille = static_cast<std::uint16_t>(unit.scheduler.LoadPermille());
    u.dropped_bytes = counters_.dropped_bytes;
    u.sent_bytes = static_cast<std::uint32_t>(counters_.sent_bytes);
    send(mavlink::Frame(mavlink::MakeHeartbeat(s), mav_seq_, frame, sizeof frame));
    send(mavlink::Frame(mavlink::MakeSysStatus(s, u), mav_seq_, frame, sizeof frame));
  }
  if (due[1] && s.attitude_valid) {
    send(mavlink::Frame(mavlink::MakeAttitude(s), mav_seq_, frame, sizeof frame));
    send(mavlink::Frame(mavlink::MakeAttitudeQuaternion(s), mav_seq_, frame, sizeof frame));
  }
  if (due[2]) send(mavlink::Frame(mavlink::MakeHighresImu(s), mav_seq_, frame, sizeof frame));
  if (due[3]) {
    if (s.attitude_valid) send(mavlink::Frame(mavlink::MakeVfrHud(s), mav_seq_, frame, sizeof frame));
    if (s.position_valid)
      send(mavlink::Frame(mavlink::MakeGlobalPositionInt(s), mav_seq_, frame, sizeof frame));
  }
  if (due[4]) {
    send(mavlink::Frame(mavlink::MakeGpsRawInt(s), mav_seq_, frame, sizeof frame));
    if (s.air_valid) send(mavlink::Frame(mavlink::MakeScaledPressure(s), mav_seq_, frame, sizeof frame));
    if (s.wind_valid) send(mavlink::Frame(mavlink::MakeWindCov(s), mav_seq_, frame, sizeof frame));
  }
}

void Output::Step(UnitContext& unit, drivers::Uart* port, std::uint64_t now_us) {
  if (settings_.profile == Profile::kNmea) StepNmea(unit, now_us);
  if (settings_.profile == Profile::kMavlink) StepMavlink(unit, now_us);
  if (port != nullptr) {
    Drain(*port);
  } else if (!queue_.Empty()) {  // no port: nothing can leave
    std::uint8_t sink[64];
    while (queue_.Pop(sink, sizeof sink) > 0) {
    }
  }
}

Output& OutputFor(UnitContext& unit) { return Bind(unit).output; }
void SetPort(UnitContext& unit, drivers::Uart* port) { Bind(unit).port = port; }
drivers::Uart* PortOf(UnitContext& unit) { return Bind(unit).port; }

void Step(UnitContext& unit, std::uint64_t now_us) {
  Runtime& rt = Bind(unit);
  rt.output.Step(unit, rt.port, now_us);
}

void PrintStatusLine(UnitContext& unit, TextOut& out) {
  Runtime& rt = Bind(unit);
  const OutputCounters& c = rt.output.counters();
  out.Str("telemetry ").Str(ToString(rt.output.settings().profile));
  if (rt.output.settings().profile != Profile::kOff)
    out.Char(' ').Uint(rt.output.settings().rate_hz).Str(" Hz");
  out.Str(rt.port != nullptr ? " port yes" : " port none")
      .Str(" messages ")
      .Uint(c.messages)
      .Str(" sent_bytes ")
      .Uint(c.sent_bytes)
      .Str(" queued_bytes ")
      .Uint(rt.output.Queued())
      .Str(" dropped_bytes ")
      .Uint(c.dropped_bytes)
      .Str(" dropped_messages ")
      .Uint(c.dropped_messages)
      .Line();
}

}  // namespace tn::app::telemetry
