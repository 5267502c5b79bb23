// Explicit instantiations of the array filter (N = 4: the tetranav cube, float on the unit and double on the
// host; N = 8: the MIMU4444 board on the host) and error texts.
#include "math/array_filter.hpp"

namespace tn::math {

const char* ArrayFilterErrorText(ArrayFilterError e) {
  switch (e) {
    case ArrayFilterError::kNone:
      return "ok";
    case ArrayFilterError::kNonFinitePosition:
      return "sensor position or mounting rotation is not finite";
    case ArrayFilterError::kDegenerateLayout:
      return "sensor positions coincide: no rotation is observable";
    case ArrayFilterError::kBadRotation:
      return "mounting rotation is not a proper rotation matrix";
    case ArrayFilterError::kBadParams:
      return "filter noise parameter is not finite or out of range";
    case ArrayFilterError::kNonFiniteInput:
      return "sensor sample is not finite";
    case ArrayFilterError::kBadTimeStep:
      return "time step is negative or not finite";
    case ArrayFilterError::kDiverged:
      return "filter state became non-finite; restarted at rest";
    case ArrayFilterError::kAnisotropicLayout:
      return "sensor layout's spread is not the same about every axis (P^T P is not m I)";
  }
  return "unknown error";
}

template class ArrayFilter<float, 4>;
template class ArrayFilter<double, 4>;
template class ArrayFilter<double, 8>;
template class ArrayRateFilter<float>;
template class ArrayRateFilter<double>;

}  // namespace tn::math
