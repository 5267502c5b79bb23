// Explicit instantiations of the accelerometer-array decoder (N = 4: the tetranav cube) and error texts.
#include "math/accel_array.hpp"

namespace tn::math {

const char* AccelArrayErrorText(AccelArrayError e) {
  switch (e) {
    case AccelArrayError::kNone:
      return "ok";
    case AccelArrayError::kNonFinitePosition:
      return "sensor position or mounting rotation is not finite";
    case AccelArrayError::kCoplanarLayout:
      return "sensor positions are coplanar or degenerate (R R^T singular); need 4+ non-coplanar sensors";
    case AccelArrayError::kBadRotation:
      return "mounting rotation is not a proper rotation matrix";
    case AccelArrayError::kBadPseudoInverse:
      return "pseudo-inverse P is not finite or R P is not close to the identity";
    case AccelArrayError::kNonFiniteInput:
      return "specific-force sample is not finite";
    case AccelArrayError::kBadTimeStep:
      return "time step is negative or not finite";
  }
  return "unknown error";
}

template class AccelArrayDecoder<float, 4>;
template class AccelArrayDecoder<double, 4>;

}  // namespace tn::math
