// The air-data instantiation of the error-state filter (InsFilter<double, N, kNumStatesAir>: wind, airspeed
// scale, true airspeed and sideslip): in a translation unit of its own, as the scale-factor one, so that the
// unit's 16-state code is compiled exactly as without it. Double only: the host tools and tests use it; the
// unit does not run it yet.
#include "math/ins/ins_filter_impl.hpp"

namespace tn::math::ins {

template class InsFilter<double, kImuBufferSize,
                         kNumStatesAir>;  // + wind and airspeed scale (tnav ins, tests)
// Its public member templates (an explicit class instantiation does not instantiate them).
template InsStatus InsFilter<double, kImuBufferSize, kNumStatesAir>::AddAirspeed<true, void>(
    const AirspeedSample<double>& s);
template InsAirOutput<double> InsFilter<double, kImuBufferSize, kNumStatesAir>::AirOutput<true, void>() const;

}  // namespace tn::math::ins
