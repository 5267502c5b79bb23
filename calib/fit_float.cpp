// General Sensor Model fit (see fit.hpp): FitErrorText and the float instantiation (target and host).
#include "calib/fit_impl.hpp"

namespace tn::calib {

const char* FitErrorText(FitError e) {
  switch (e) {
    case FitError::kNone:
      return "usable";
    case FitError::kTooFewPoses:
      return "too few poses (the residuals must outnumber the unknowns)";
    case FitError::kNonFinite:
      return "a pose holds NaN/Inf or a negative reference magnitude";
    case FitError::kCoplanar:
      return "the readings lie in one plane: the sensor was not turned through 3D";
    case FitError::kNoReference:
      return "all reference magnitudes are zero";
    case FitError::kSingular:
      return "singular: the poses do not determine every parameter";
    case FitError::kDiverged:
      return "diverged (non-finite cost or failed solve)";
    case FitError::kNotConverged:
      return "not converged within the iteration limit";
    case FitError::kResidualTooLarge:
      return "residual too large for the sensor model";
    case FitError::kNotStarted:
      return "fit not started";
    case FitError::kAboveNoise:
      return "residual far above the sensor noise: a disturbance during the capture (a magnet or steel "
             "moving "
             "nearby, the unit bumped) or the wrong model";
  }
  return "unknown";
}

template class SensorFitter<float, kMaxPoses>;

}  // namespace tn::calib
