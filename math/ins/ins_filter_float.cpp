// The 16-state float instantiations of the error-state filter (the unit, the bench image, tests).
#include "math/ins/ins_filter_impl.hpp"

namespace tn::math::ins {

template class InsFilter<float>;
template class InsFilter<float, 64>;  // the unit (nav_system.hpp; its 0.31 s delay: unit_ins_params.hpp)
template class InsFilter<float, 1>;   // no fusion delay: the smallest footprint (bench image, tests)

}  // namespace tn::math::ins
