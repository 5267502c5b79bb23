// The SELF_CALIBRATE session's console reports (CAL/SELF_CALIBRATE lines: docs/console.md): the fit report
// per channel, the magnetometer coverage and the session status. The state machine is in session.cpp.
#include <cmath>

#include "firmware/app/calibration/session.hpp"

namespace tn::app::calibration {
namespace {

void PrintVec(TextOut& out, const calib::Vec3<float>& v, unsigned dec) {
  for (int i = 0; i < 3; ++i) out.Char(' ').Fixed(v(i), dec);
}

// Row `row` of `m` element by element (a row's transpose would instantiate an Eigen assignment that the -O2
// estimator shares: this file is compiled -Os on the board).
void PrintRow(TextOut& out, const calib::Mat3<float>& m, int row, unsigned dec) {
  for (int c = 0; c < 3; ++c) out.Char(' ').Fixed(m(row, c), dec);
}

}  // namespace

void Session::PrintCoverage(TextOut& out) const {
  out.Str("SELF_CALIBRATE MAG coverage ")
      .Int(static_cast<int>(100.0f * bins_.covered_fraction() + 0.5f))
      .Str("% (")
      .Int(bins_.covered())
      .Char('/')
      .Int(bins_.cells())
      .Str(" cells)");
  const int per_face = bins_.edge() * bins_.edge();
  bool any = false;
  for (int f = 0; f < 6; ++f) {
    if (2 * bins_.face_covered(f) >= per_face) continue;
    out.Str(any ? " " : " gaps:").Str(" field along ").Str(calib::FaceName(f));
    any = true;
  }
  if (!any) out.Str(" no gaps");
  out.Line();
}

void Session::PrintReport(std::size_t ch, TextOut& out) const {
  const Report& r = report_[ch];
  const char* unit = UnitName(cfg_.kind);
  const unsigned dec = cfg_.kind == SensorKind::kMag ? 1 : 5;
  const bool few_dof = (r.warnings & calib::kWarnFewSpareDof) != 0;
  out.Str(SlotName(slot0_ + ch))
      .Str(!r.usable ? " BAD" : (few_dof ? " USABLE" : " GOOD"))
      .Str(" poses ")
      .Int(poses_[ch].size())
      .Str(" used ")
      .Int(r.n_poses_used)
      .Str(" params ")
      .Int(r.parameters_determined)
      .Str(" iter ")
      .Int(r.iterations)
      .Str(" residual_rms ")
      .Fixed(r.residual_rms, dec + 1)
      .Char(' ')
      .Str(unit)
      .Line();
  if (!r.usable) out.Str("  reason: ").Str(calib::FitErrorText(r.error)).Line();
  if (r.noise_source != calib::NoiseSource::kNone) {
    out.Str("  noise ")
        .Fixed(r.noise_out, dec + 1)
        .Char(' ')
        .Str(unit)
        .Str(" floor ")
        .Fixed(r.noise_floor, dec + 1)
        .Str(" ratio ")
        .Fixed(r.noise_ratio, 2)
        .Str(r.noise_ratio > params_.max_noise_ratio ? " HIGH" : " ok")
        .Line();
  }
  if (r.n_unknowns > 0) {
    out.Str("  dof residuals ")
        .Int(r.n_residuals)
        .Str(" unknowns ")
        .Int(r.n_unknowns)
        .Str(few_dof ? " (GOOD needs " : " (")
        .Int(static_cast<int>(params_.good_dof_factor) * r.n_unknowns)
        .Str(few_dof ? ")" : " needed for GOOD)")
        .Line();
  }
  if (cfg_.kind != SensorKind::kGyro) {
    out.Str("  coverage axes ")
        .Int(r.coverage.axes_covered)
        .Str("/6 resultant ")
        .Fixed(r.coverage.mean_resultant, 3)
        .Str(" spread ")
        .Fixed(r.coverage.min_spread, 3)
        .Str(r.coverage.poor ? " POOR" : " ok")
        .Line();
  }
  out.Str("  outliers ").Int(r.n_outliers);
  int shown = 0;
  for (int k = 0; k < poses_[ch].size() && shown < 8; ++k) {
    if (r.outlier[static_cast<std::size_t>(k)]) {
      out.Str(shown == 0 ? ": pose" : ",").Char(' ').Int(k);
      ++shown;
    }
  }
  out.Line();
  if (r.warnings != 0) {
    out.Str("  warnings:");
    if ((r.warnings & calib::kWarnPoorCoverage) != 0) out.Str(" poor sphere coverage;");
    if ((r.warnings & calib::kWarnOutliers) != 0) out.Str(" outlier poses;");
    if ((r.warnings & calib::kWarnTemperatureSpread) != 0) out.Str(" temperature not stable;");
    if (few_dof) out.Str(" few spare degrees of freedom;");
    out.Line();
  }
  if (r.parameters_determined == 0) return;
  out.Str("  bias");
  PrintVec(out, r.model.bias, dec);
  out.Str(" +-");
  PrintVec(out, r.bias_std, dec);
  out.Line();
  if (r.temperature_fitted) {
    out.Str("  temperature T_cal ").Fixed(r.model.t_cal_c, 2).Str(" C bias_drift");
    PrintVec(out, r.model.bias_drift_per_c, dec + 2);
    out.Str(" +-");
    PrintVec(out, r.bias_drift_std, dec + 2);
    out.Char(' ').Str(unit).Str("/C");
    if (cfg_.kind != SensorKind::kGyro) {
      out.Str(" scale_drift ")
          .Fixed(r.model.scale_drift_per_c, 6)
          .Str(" +- ")
          .Fixed(r.scale_drift_std, 6)
          .Str(" /C");
    }
    out.Line();
  }
  if (cfg_.kind == SensorKind::kGyro) return;
  for (int row = 0; row < 3; ++row) {
    out.Str("  matrix row ").Int(row);
    PrintRow(out, r.model.matrix, row, 6);
    out.Str(" +-");
    PrintRow(out, r.matrix_std, row, 6);
    out.Line();
  }
}

void Session::PrintStatus(TextOut& out) const {
  out.Str("SELF_CALIBRATE ").Str(StateName(state_));
  if (state_ == SessionState::kIdle) {
    if (result_.finished) {
      out.Str(" last ").Str(KindName(result_.kind)).Str(result_.stored ? " stored" : " not stored");
    } else if (result_.aborted) {
      out.Str(" last aborted");
    }
    out.Line();
    return;
  }
  out.Char(' ').Str(KindName(cfg_.kind)).Str(" poses");
  for (std::size_t c = 0; c < n_ch_; ++c) out.Char(' ').Int(poses_[c].size());
  out.Str(" samples ").Uint(samples_).Str(" gaps ").Uint(gaps_);
  if (cfg_.kind == SensorKind::kAccel) out.Str(" labelled ").Int(labelled_poses(0));
  if (cfg_.kind == SensorKind::kMag && state_ == SessionState::kCollecting) {
    out.Str(" coverage ")
        .Int(static_cast<int>(100.0f * bins_.covered_fraction() + 0.5f))
        .Str("% noise ")
        .Fixed(noise_.Sigma(), 0)
        .Str(" nT");
  }
  if (state_ == SessionState::kFitting) out.Str(" sensor ").Uint(cur_ch_).Str(" slices ").Uint(slices_);
  if (cfg_.auto_poses > 0) out.Str(" auto_at ").Uint(cfg_.auto_poses);
  out.Line();
}

}  // namespace tn::app::calibration
