// Array decoder, kImuRate_hz (200 Hz), runs after acquisition. Hook: AppHooks::array_decoder (NavSystem's:
// the gyro-free array solution from math/ beside the gyros). Without a decoder installed the sample is
// dropped (nothing downstream to feed).
#include "firmware/app/app.hpp"
#include "firmware/app/tasks/tasks.hpp"

namespace tn::app::tasks {

bool ArrayDecoder(void* ctx) {
  App& app = *static_cast<App*>(ctx);
  AppData& d = app.data();
  if (!d.imu_raw.valid) return false;
  tn::app::ArrayDecoder* decoder = app.hooks().array_decoder;
  if (decoder != nullptr) {
    ImuSample sample;
    if (decoder->Decode(d.imu_raw, sample) == Status::kOk && sample.valid) {
      d.imu = sample;
      ++d.decoded_samples;
    } else {
      d.imu.valid = false;
      ++d.task_errors;
    }
  }
  d.imu_raw.valid = false;  // each raw sample is decoded once
  return false;
}

}  // namespace tn::app::tasks
