// The 16-state double instantiation of the error-state filter (tnav ins, tests), with its smoother tap: in a
// translation unit of its own, so that the float code is compiled as without the tap (GCC's inliner budgets
// are per translation unit).
#include "math/ins/ins_filter_impl.hpp"

namespace tn::math::ins {

template class InsFilter<double>;

}  // namespace tn::math::ins
