// Calibration optimizer, background: runs in idle time in bounded slices (Scheduler starts a slice only when
// its budget fits before the next periodic release). Hook: AppHooks::calibration (a BackgroundJob, e.g. the
// SELF_CALIBRATE fit from calib/). Without a job it has nothing to do and returns false at once.
#include "firmware/app/app.hpp"
#include "firmware/app/calibration/calibration_set.hpp"
#include "firmware/app/tasks/tasks.hpp"

namespace tn::app::tasks {

bool CalibrationOptimizer(void* ctx) {
  App& app = *static_cast<App*>(ctx);
  if (app.hooks().settings_store != nullptr) {  // a settings save: one EEPROM transaction per slice
    if (!app.hooks().settings_store->Step()) {
      app.hooks().settings_store = nullptr;
      calibration::OnStoreFinished(app);
    }
    return true;
  }
  BackgroundJob* job = app.hooks().calibration;
  if (job == nullptr) return false;
  ++app.data().calibration_slices;
  const bool more = job->Step();
  if (!more) app.hooks().calibration = nullptr;  // finished: the job reports its result itself
  return more;
}

}  // namespace tn::app::tasks
