// Accelerometer/gyro acquisition, kImuRate_hz (200 Hz). Hook: AppHooks::imu_source (NavSystem's, on the
// SensorFeed: the H48C array and the LISY300 gyros). Each sample goes through the unit's sensor front end
// (firmware/app/front_end.hpp: the raw-stream observers, then the stored calibration) into AppData::imu_raw
// for the array decoder. Without a source installed the task has nothing to read and only runs.
#include "firmware/app/app.hpp"
#include "firmware/app/services.hpp"
#include "firmware/app/tasks/tasks.hpp"

namespace tn::app::tasks {

bool AccelGyroAcquisition(void* ctx) {
  App& app = *static_cast<App*>(ctx);
  ImuSource* source = app.hooks().imu_source;
  if (source == nullptr) return false;
  ImuRaw raw;
  if (source->Read(app.platform().clock.NowUs(), raw) == Status::kOk && raw.valid) {
    app.services().front_end.Imu(app, raw);
    app.data().imu_raw = raw;
    ++app.data().raw_samples;
  } else {
    app.data().imu_raw.valid = false;
    ++app.data().task_errors;
  }
  return false;
}

}  // namespace tn::app::tasks
