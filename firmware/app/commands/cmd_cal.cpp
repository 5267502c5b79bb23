// CAL SHOW: the stored calibration (per sensor: fitted or identity, matrix, bias, temperature terms when
// fitted, residual, poses). CAL CLEAR: stores an empty calibration (every sensor back to identity: raw
// readings pass through).
#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/calibration/session.hpp"
#include "firmware/app/console.hpp"

namespace {

using tn::app::CommandResult;
namespace cal = tn::app::calibration;

void Show(tn::app::UnitContext& unit, tn::app::TextOut& out) {
  const cal::CalibrationSet& set = cal::Active(unit);
  out.Str("CAL record ").Uint(cal::StoredSequence(unit)).Str(" valid_mask ").Uint(set.valid_mask).Line();
  cal::PrintStoreReport(unit, out);
  cal::PrintWear(unit, out);
  for (std::size_t s = 0; s < cal::kSlotCount; ++s) {
    const tn::calib::SensorModel<float>& m = set.model[s];
    const bool valid = (set.valid_mask & (1u << s)) != 0;
    out.Str(cal::SlotName(s)).Str(valid ? " calibrated" : " identity");
    if (!valid) {
      out.Line();
      continue;
    }
    const unsigned dec = s == cal::kMag ? 1 : 5;
    out.Str(" poses ")
        .Uint(set.poses[s])
        .Str(" params ")
        .Uint(set.parameters[s])
        .Str(" residual_rms ")
        .Fixed(set.residual_rms[s], dec + 1)
        .Line();
    out.Str("  bias");
    for (int i = 0; i < 3; ++i) out.Char(' ').Fixed(m.bias(i), dec);
    out.Line();
    if (m.has_temperature) {
      out.Str("  temperature T_cal ").Fixed(m.t_cal_c, 2).Str(" C bias_drift");
      for (int i = 0; i < 3; ++i) out.Char(' ').Fixed(m.bias_drift_per_c(i), dec + 2);
      out.Str(" /C scale_drift ").Fixed(m.scale_drift_per_c, 6).Str(" /C").Line();
    }
    for (int r = 0; r < 3; ++r) {
      out.Str("  matrix row ").Int(r);
      for (int c = 0; c < 3; ++c) out.Char(' ').Fixed(m.matrix(r, c), 6);
      out.Line();
    }
  }
}

CommandResult Run(const tn::app::CommandArgs& args, tn::app::CommandContext& ctx) {
  if (args.argc != 2) return CommandResult::kBadArgs;
  if (ctx.unit == nullptr) {
    ctx.out.Str("ERROR no application").Line();
    return CommandResult::kFailed;
  }
  tn::app::UnitContext& unit = *ctx.unit;
  if (tn::app::EqualsIgnoreCase(args.argv[1], "SHOW")) {
    Show(unit, ctx.out);
    return CommandResult::kOk;
  }
  if (tn::app::EqualsIgnoreCase(args.argv[1], "CLEAR")) {
    if (cal::SessionActive(unit)) {
      ctx.out.Str("ERROR CAL CLEAR: busy (SELF_CALIBRATE running)").Line();
      return CommandResult::kFailed;
    }
    const tn::app::Status s = cal::SaveAndActivate(unit, cal::CalibrationSet{});
    if (s != tn::app::Status::kOk) {
      ctx.out.Str("ERROR CAL CLEAR: ").Str(tn::app::ToString(s)).Line();
      return CommandResult::kFailed;
    }
    ctx.out.Str("CAL cleared (record ").Uint(cal::StoredSequence(unit)).Str(")").Line();
    return CommandResult::kOk;
  }
  return CommandResult::kBadArgs;
}

}  // namespace

TN_CONSOLE_COMMAND(cal, "CAL", "CAL SHOW|CLEAR", "show the stored calibration, or reset it to identity", Run);
