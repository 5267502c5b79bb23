// General Sensor Model fit (see fit.hpp): the double instantiation, for the host tools and tests only. On the
// target (TETRANAV_TARGET) this file compiles to nothing: the firmware uses SensorFitter<float> (see fit.hpp
// for why float suffices), and leaving double out halves the target build's share of this heavy template.
#if !defined(TETRANAV_TARGET)
#include "calib/fit_impl.hpp"

namespace tn::calib {

template class SensorFitter<double, kMaxPoses>;

}  // namespace tn::calib
#endif  // !TETRANAV_TARGET
