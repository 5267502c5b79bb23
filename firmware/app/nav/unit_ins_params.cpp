#include "firmware/app/nav/unit_ins_params.hpp"

namespace tn::app::nav {

template math::ins::InsParams<float> UnitInsParams<float>();

}  // namespace tn::app::nav
