// The unit's air-data instantiation of the error-state filter (InsFilter<float, 64, kNumStatesAir>: wind,
// airspeed scale, true airspeed and sideslip; the double one, for the host tools and tests, is
// ins_filter_air_double.cpp): in a translation unit of its own, as the scale-factor one, so that the 16-state
// code is compiled exactly as without it. The unit's NavSystem (firmware/app/nav/nav_system.hpp) runs this
// build always, fusing airspeed only with the AIR FUSION setting; without airspeed samples its 16 navigation
// states evolve bit for bit as in the 16-state build (docs/estimator.md "The unit's airspeed update").
#include "math/ins/ins_filter_impl.hpp"

namespace tn::math::ins {

template class InsFilter<float, 64, kNumStatesAir>;  // the unit (nav_system.hpp kEkfBuffer)
template InsStatus InsFilter<float, 64, kNumStatesAir>::AddAirspeed<true, void>(
    const AirspeedSample<float>& s);
template InsAirOutput<float> InsFilter<float, 64, kNumStatesAir>::AirOutput<true, void>() const;
template void InsFilter<float, 64, kNumStatesAir>::SetAirParams<true, void>(const InsAirParams<float>& air);

}  // namespace tn::math::ins
