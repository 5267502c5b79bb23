// The one const task table, in priority order (Scheduler::Poll runs the first due task). The 200 Hz chain
// comes first so acquisition -> decoder -> mechanization run back to back in one tick.
#include "firmware/app/app.hpp"
#include "firmware/app/task_rates.hpp"
#include "firmware/app/tasks/tasks.hpp"

namespace tn::app {

// budget_us: expected worst execution time at 168 MHz (overruns are counted, not enforced); for the
// background task it is the slice length the scheduler must have free before it starts a slice.
// constexpr (so the static_assert can check it); external linkage from the extern declaration in app.hpp.
constexpr TaskSpec kTaskTable[] = {
    {"accel_gyro", kImuRate_hz, 400, &tasks::AccelGyroAcquisition},
    {"array_decoder", kImuRate_hz, 300, &tasks::ArrayDecoder},
    {"mechanization", kImuRate_hz, 500, &tasks::Mechanization},
    {"magnetometer", kMagRate_hz, 300, &tasks::PeriodicSensor<&AppHooks::magnetometer>},
    {"gps", kGpsRate_hz, 500, &tasks::PeriodicSensor<&AppHooks::gps>},
    {"air_data", kAirRate_hz, 500, &tasks::PeriodicSensor<&AppHooks::air_data>},
    {"console", kConsoleRate_hz, 3000, &tasks::ConsoleTask},
    // telemetry: one NMEA set (8 sentences, ~600 B) or one group of MAVLink frames, then a non-blocking
    // drain.
    {"telemetry", kTelemetryRate_hz, 400, &tasks::Telemetry},
    // cal_optimizer: a SELF_CALIBRATE slice is one bounded piece of the fit: pass one (~132k instructions at
    // 256 poses), the solve, the cost over one block of 32 poses (~56k), the report (~189k), one printed
    // report or the verdict (firmware/bench/bench_calib.cpp): at most 1.13 ms at 168 MHz, within the 1.5 ms
    // budget.
    {"cal_optimizer", 0, 1500, &tasks::CalibrationOptimizer},
};
static_assert(RatesValid(kTaskTable, sizeof(kTaskTable) / sizeof(kTaskTable[0])),
              "every rate must divide 1 s in whole microseconds");
const std::size_t kTaskCount = sizeof(kTaskTable) / sizeof(kTaskTable[0]);

}  // namespace tn::app
