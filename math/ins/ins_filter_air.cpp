// The air-data instantiations of the error-state filter (InsFilter<T, N, kNumStatesAir>: wind, airspeed
// scale, true airspeed and sideslip): in a translation unit of their own, as the scale-factor one, so that
// the 16-state code is compiled exactly as without them. Double: the host tools and tests. Float with the
// unit's 64-sample buffer: the unit's NavSystem (firmware/app/nav/nav_system.hpp: it runs this build always,
// fusing airspeed only with the AIR FUSION setting; without airspeed samples its 16 navigation states
// evolve bit for bit as in the 16-state build, docs/estimator.md "The unit's airspeed update").
#include "math/ins/ins_filter_impl.hpp"

namespace tn::math::ins {

template class InsFilter<double, kImuBufferSize,
                         kNumStatesAir>;  // + wind and airspeed scale (tnav ins, tests)
// Its public member templates (an explicit class instantiation does not instantiate them).
template InsStatus InsFilter<double, kImuBufferSize, kNumStatesAir>::AddAirspeed<true, void>(
    const AirspeedSample<double>& s);
template InsAirOutput<double> InsFilter<double, kImuBufferSize, kNumStatesAir>::AirOutput<true, void>() const;
template void InsFilter<double, kImuBufferSize, kNumStatesAir>::SetAirParams<true, void>(
    const InsAirParams<double>& air);

template class InsFilter<float, 64, kNumStatesAir>;  // the unit (nav_system.hpp kEkfBuffer)
template InsStatus InsFilter<float, 64, kNumStatesAir>::AddAirspeed<true, void>(
    const AirspeedSample<float>& s);
template InsAirOutput<float> InsFilter<float, 64, kNumStatesAir>::AirOutput<true, void>() const;
template void InsFilter<float, 64, kNumStatesAir>::SetAirParams<true, void>(const InsAirParams<float>& air);

}  // namespace tn::math::ins
