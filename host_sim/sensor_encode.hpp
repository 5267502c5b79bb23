// Encoders from physical quantities to what the unit's seed sensors would have delivered: the inverse of the
// drivers' conversion functions (drivers/h48c, lisy300al, hmc5883l, scp1000, mpxv7002dp), the NMEA sentences
// the GPS driver reads, the accelerometer array's lever-arm terms and the 1976 troposphere. The synthetic
// recording (synth_recording.cpp) and the flight-log re-encoding (flightlog/flight_tnr.cpp) both build their
// frames from these, so there is one copy of each.
#pragma once

#include <cstdint>
#include <string>

#include "drivers/recording/format.hpp"
#include "host_sim/recording_io.hpp"

namespace tn::host {

/// NMEA 0183 checksum (XOR of the bytes between '$' and '*').
std::uint8_t NmeaChecksum(const std::string& body);
/// "$" + body + "*HH" (no CR LF: the recording stores a sentence without it).
std::string NmeaSentence(const std::string& body);
/// ddmm.mmmmm,N|S and dddmm.mmmmm,E|W (5 decimals of a minute: 1.9 mm of latitude).
std::string NmeaLatField(double lat_deg);
std::string NmeaLonField(double lon_deg);
/// "hhmmss.ss" and "ddmmyy" of a UTC time given as seconds since 1970 (fractions kept to 0.01 s).
void NmeaUtcFields(double unix_s, std::string& hhmmss, std::string& ddmmyy);

/// One GPS fix as the unit's receiver reports it.
struct NmeaFix {
  double unix_s = 0;  ///< UTC of the fix [s since 1970]
  double lat_deg = 0, lon_deg = 0;
  double alt_msl_m = 0;    ///< height above mean sea level [m]
  double geoid_sep_m = 0;  ///< geoid height above the ellipsoid [m]
  double vel_north_mps = 0, vel_east_mps = 0;
  int quality = 1;  ///< GGA fix quality (1 GPS, 2 DGPS, 4 RTK fixed, 5 RTK float)
  int sats = 8;
  double hdop = 0.9;
};
/// The GGA, RMC and GSA sentences of one fix (the set a SiRF III sends each second; the GPS driver reads GGA
/// for position and height, RMC for date, speed and track, GSA for the fix mode).
void NmeaFixSentences(const NmeaFix& fix, std::string& gga, std::string& rmc, std::string& gsa);

/// US Standard Atmosphere 1976 troposphere (0-11 km geopotential): pressure [Pa] and temperature [K] at a
/// height above mean sea level. Written out here so that the generators do not depend on math/atmosphere.
void Troposphere(double h_msl_m, double& p_pa, double& t_k);
/// Height above mean sea level [m] of a static pressure [Pa] in the same troposphere (the inverse).
double TroposphereHeight_m(double p_pa);

/// Sensor positions of the tetrahedral array inscribed in a cube of side `side_m`, body axes [m] (the order
/// and signs of the unit's array: docs/accel_array.md).
void TetrahedronPositions(double side_m, double r_body_m[4][3]);
/// Specific force at each array position: f + alpha x r + w x (w x r) (rigid body; sensor axes = body axes).
/// `out` holds 4 x (x, y, z) [m/s^2].
void ArraySpecificForce(const double f_body_mps2[3], const double omega_body_radps[3],
                        const double alpha_body_radps2[3], const double r_body_m[4][3], double out[12]);

/// The inverse of a seed sensor's driver: a value in SI to the sensor's output code (rounded to the nearest
/// step, clipped at the sensor's range as the sensor itself clips), and that code back through the driver's
/// own conversion function. `clipped` counts values beyond the range.
struct SensorQuantiser {
  std::uint64_t values = 0;   ///< values encoded
  std::uint64_t clipped = 0;  ///< values beyond the sensor's range (clipped)
  /// H48C axis at +-(saturation code) around Vref 2048 (about +-2.95 g) -> H48cAccelMps2 [m/s^2].
  double H48c(double accel_mps2);
  /// LISY300 code at +-300 deg/s around 512 -> Lisy300RateRadps [rad/s].
  double Lisy300(double rate_radps);
  /// HMC5883L counts at gain 1 (+-2047: +-1.88 G; the 12-bit output) -> Hmc5883lFieldNt [nT].
  double Hmc5883l(double field_nt);
  /// SCP1000 pressure (19-bit, 0.25 Pa; 30-120 kPa, its rated range) -> Scp1000PressurePa [Pa].
  double Scp1000Pressure(double p_pa);
  /// SCP1000 temperature (14-bit, 0.05 C; -20..70 C) -> Scp1000TemperatureC [C].
  double Scp1000Temperature(double t_c);
  /// MPXV7002DP output code at the nominal 5 V supply (code 3103 through the 1:2 divider; +-2 kPa) ->
  /// Mpxv7002DifferentialPa [Pa].
  double Mpxv7002(double diff_pa);
};

/// Appends a numeric frame (n values) / one NMEA sentence to a recording.
void PushValues(Recording& rec, drivers::recording::FrameType type, std::uint64_t t_us, const double* v,
                int n);
void PushText(Recording& rec, std::uint64_t t_us, const std::string& s);
/// The same frames, filled in place.
drivers::recording::Frame ValuesFrame(drivers::recording::FrameType type, std::uint64_t t_us, const double* v,
                                      int n);
drivers::recording::Frame TextFrame(std::uint64_t t_us, const std::string& s);

}  // namespace tn::host
