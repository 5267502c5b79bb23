// Strapdown mechanization, kImuRate_hz (200 Hz), runs after the decoder. Hook: AppHooks::mechanizer
// (NavSystem's: the estimator, math/ins/). Without one the sample is consumed and counted.
#include "firmware/app/app.hpp"
#include "firmware/app/tasks/tasks.hpp"

namespace tn::app::tasks {

bool Mechanization(void* ctx) {
  App& app = *static_cast<App*>(ctx);
  AppData& d = app.data();
  if (!d.imu.valid) return false;
  if (app.hooks().mechanizer != nullptr && app.hooks().mechanizer->Update(d.imu) != Status::kOk) {
    ++d.task_errors;
  }
  ++d.mechanized_samples;
  d.imu.valid = false;  // each sample is integrated once
  return false;
}

}  // namespace tn::app::tasks
