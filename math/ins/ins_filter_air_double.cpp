// The double air-data instantiation of the error-state filter (InsFilter<double, N, kNumStatesAir>: wind,
// airspeed scale, true airspeed and sideslip) for the host tools and tests: in a translation unit of its own,
// so that the target presets, which do not use it, do not compile it (math/ins/CMakeLists.txt).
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

}  // namespace tn::math::ins
