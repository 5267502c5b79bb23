// The unit's stored calibration: one General Sensor Model (calib/sensor_model.hpp) per 3-axis sensor, the
// record it is saved as in the RecordStore (two flash slots, CRC + sequence), and the copy in RAM that the
// acquisition path applies (firmware/app/calibration/apply.hpp).
#pragma once

#include <cstddef>
#include <cstdint>

#include "calib/sensor_model.hpp"
#include "firmware/app/record_store.hpp"
#include "firmware/app/status.hpp"

namespace tn::app {
struct UnitContext;
class TextOut;
}  // namespace tn::app

namespace tn::app::calibration {

/// Sensors with a model. kAccel0..3: the array's four H48C (sensor frames, m/s^2); kGyro: the LISY300 triad
/// (rad/s); kMag: the HMC5883L (nT). "raw" for every model is the driver's nominal SI reading.
enum Slot : std::uint8_t { kAccel0 = 0, kAccel1, kAccel2, kAccel3, kGyro, kMag, kSlotCount };
const char* SlotName(std::size_t slot);  ///< "accel0".."accel3", "gyro", "mag"

struct CalibrationSet {
  calib::SensorModel<float> model[kSlotCount];  ///< identity where not calibrated
  std::uint32_t valid_mask = 0;                 ///< bit i: model[i] comes from a good fit
  float residual_rms[kSlotCount] = {};          ///< fit residual RMS, output unit (0 where not calibrated)
  std::uint16_t poses[kSlotCount] = {};         ///< poses used by the fit
  std::uint8_t parameters[kSlotCount] = {};     ///< parameters determined (9, 12; 3 for a gyro bias)
};

/// Record layout (little endian): "TNCA" magic u32, version u16, slot count u16, valid_mask u32, then per
/// slot 9 matrix (row major) + 3 bias + 3 bias drift + scale drift + T_cal + has_temperature + residual_rms
/// floats (19 floats), poses u16, parameters u8, pad u8. The RecordStore adds its own CRC and sequence
/// number.
inline constexpr std::uint32_t kRecordMagic = 0x41434E54u;  // "TNCA"
inline constexpr std::uint16_t kRecordVersion = 1;
inline constexpr std::size_t kSlotBytes = 19 * 4 + 4;
inline constexpr std::size_t kRecordSize = 12 + kSlotCount * kSlotBytes;

/// Serialises `set` into exactly kRecordSize bytes; false when cap is too small.
[[nodiscard]] bool EncodeRecord(const CalibrationSet& set, std::uint8_t* out, std::size_t cap);
/// Parses a record; false (out unchanged) on a wrong magic/version/size or non-finite numbers.
[[nodiscard]] bool DecodeRecord(const std::uint8_t* data, std::size_t len, CalibrationSet& out);

/// The calibration a unit holds in RAM (Services::calibration, firmware/app/services.hpp): loaded from the
/// unit's record store on first use.
struct CalibrationRuntime {
  bool loaded = false;  ///< Reload ran once (the first use loads)
  CalibrationSet active;
  bool bypass = false;
  LoadReport load;                     ///< what the last Reload found in the store
  std::uint16_t rejected_version = 0;  ///< record version of load.rejected_slot (0: not a calibration record)
  bool have_storage = false;
};

/// The calibration in RAM for `unit` (unit.calibration, loaded from its record store on first use;
/// identity when there is no valid record or no storage).
const CalibrationSet& Active(UnitContext& unit);
/// True while a SELF_CALIBRATE session collects: Apply*() then pass readings through unchanged.
bool Bypassed(UnitContext& unit);
void SetBypass(UnitContext& unit, bool bypass);

/// Saves `set` as the new record and makes it active. Errors: kUnavailable (no storage), the store's error
/// (the RAM copy and the previous record stay unchanged on any error).
Status SaveAndActivate(UnitContext& unit, const CalibrationSet& set);
/// Reloads the RAM copy from the record store; kUnavailable when there is no valid record (identity active).
Status Reload(UnitContext& unit);
/// Sequence number of the newest stored record (0: none).
std::uint32_t StoredSequence(UnitContext& unit);
/// One line "CAL store ...": the record in use and its slot, a newer record passed over because it passes its
/// CRC but does not decode (e.g. another record version), or that there is none. Printed at boot and by CAL
/// SHOW.
void PrintStoreReport(UnitContext& unit, TextOut& out);
/// One line "CAL wear ...": saves so far and the erase/write cycles they cost per slot against the medium's
/// endurance, and (EEPROM) the page writes since start-up.
void PrintWear(UnitContext& unit, TextOut& out);
/// Called by the cal_optimizer task when a background (EEPROM) save ends: reports it and updates the record
/// the store report names.
void OnStoreFinished(UnitContext& unit);

/// Other settings stored after the calibration in the same record (the "tail", e.g. the telemetry output
/// profile, firmware/app/telemetry/output.hpp): at most kMaxTailSize bytes, kept unchanged when the
/// calibration is saved; records without a tail (older firmware) load as before.
inline constexpr std::size_t kMaxTailSize = 32;
/// The stored tail (len 0 when the record has none). Errors: kUnavailable (no storage or no record),
/// kDataLoss.
Status LoadTail(UnitContext& unit, std::uint8_t* out, std::size_t cap, std::size_t& len);
/// Stores `tail` with the stored calibration (identity when none is stored); the active calibration is not
/// changed. Errors: kInvalidArgument (too long), kUnavailable (no storage), kDataLoss (the stored record is
/// not readable: it is not overwritten), the store's error.
Status SaveTail(UnitContext& unit, const std::uint8_t* tail, std::size_t len);

/// The tail is a row of kTailBlockBytes blocks, each opening with its owner's 4-byte little-endian magic
/// (the telemetry output's "TNOS", the airspeed update's "TNAS", firmware/app/nav/air_fusion.hpp); a tail of
/// one block is what older firmware stored. A block is found by its magic wherever it is.
inline constexpr std::size_t kTailBlockBytes = 8;
/// Copies the stored block of `magic` into `out`. Errors: those of LoadTail, and kUnavailable when the
/// tail holds no such block.
Status LoadTailBlock(UnitContext& unit, std::uint32_t magic, std::uint8_t* out);
/// Stores `block` (kTailBlockBytes, its magic first) in place of the stored block with the same magic, or
/// after the others; the other blocks are kept byte for byte. Errors: kInvalidArgument (no room in
/// kMaxTailSize), those of SaveTail.
Status SaveTailBlock(UnitContext& unit, const std::uint8_t* block);

}  // namespace tn::app::calibration
