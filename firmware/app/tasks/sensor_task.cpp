// The slower sensor tasks, one body for all three: magnetometer (HMC5883L, kMagRate_hz: the part's 75 Hz
// maximum rounded to a rate that divides 1 s), gps (PMB-648 NMEA intake, kGpsRate_hz: drains the USART2
// receive ring; the receiver sends 1 fix per second) and air_data (SCP1000 static, MPXV7002DP differential,
// SHT11/DS1620 temperatures, kAirRate_hz). Each runs its AppHooks PeriodicHook (NavSystem's: feed reads
// through the sensor front end, firmware/app/front_end.hpp, into the estimator); without one the task only
// runs and is accounted.
#include "firmware/app/app.hpp"
#include "firmware/app/tasks/tasks.hpp"

namespace tn::app::tasks {

template <PeriodicHook* AppHooks::*kHook>
bool PeriodicSensor(void* ctx) {
  App& app = *static_cast<App*>(ctx);
  PeriodicHook* hook = app.hooks().*kHook;
  if (hook != nullptr && hook->Step(app, app.platform().clock.NowUs()) != Status::kOk) {
    ++app.data().task_errors;
  }
  return false;
}

template bool PeriodicSensor<&AppHooks::magnetometer>(void* ctx);
template bool PeriodicSensor<&AppHooks::gps>(void* ctx);
template bool PeriodicSensor<&AppHooks::air_data>(void* ctx);

}  // namespace tn::app::tasks
