// The scale-factor instantiations of the error-state filter (InsFilter<T, N, kNumStatesScale>): in a
// translation unit of their own, so that the unit's 16-state code is compiled exactly as without them (GCC's
// inliner budgets are per translation unit).
#include "math/ins/ins_filter_impl.hpp"

namespace tn::math::ins {

template class InsFilter<double, kImuBufferSize, kNumStatesScale>;  // + scale factors (tnav ins, tests)
template class InsFilter<float, kImuBufferSize, kNumStatesScale>;

}  // namespace tn::math::ins
