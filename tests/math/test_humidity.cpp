// Humidity against published references.
//  [IF97]  IAPWS-IF97 (IAPWS R7-97, 2007), Table 35, verification value of the saturation-pressure equation:
//          T = 300 K -> ps = 0.353658941e-2 MPa. Triple point of water (IAPWS): 611.657 Pa at 273.16 K.
//  [WPVT]  Table "Vapour pressure of water" (Wikipedia, values in kPa at 0..50 C, 4-5 significant digits).
//  [CIPM]  CIPM-2007 equation for the density of moist air (Picard, Davis, Glaeser, Fujii, Metrologia 45
//  (2008)
//          149-155; constants of CIPM-81/91), written out independently below as the forward model; it
//          includes the compressibility factor Z (about 0.9996), so the ideal-gas mixture agrees to about
//          0.05%.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "math/air_data.hpp"
#include "math/humidity.hpp"

namespace hum = tn::math::humidity;

namespace {

// [CIPM] density of moist air, p in Pa, T in K, h relative humidity 0..1.
double CipmDensity(double p, double t_K, double h) {
  const double A = 1.2378847e-5, B = -1.9121316e-2, C = 33.93711047, D = -6.3431645e3;
  const double alpha = 1.00062, beta = 3.14e-8, gamma = 5.6e-7;
  const double a0 = 1.58123e-6, a1 = -2.9331e-8, a2 = 1.1043e-10, b0 = 5.707e-6, b1 = -2.051e-8;
  const double c0 = 1.9898e-4, c1 = -2.376e-6, d = 1.83e-11, e = -0.765e-8;
  const double R = 8.314472, Ma = 28.96546e-3, Mv = 18.01528e-3;
  const double psv = std::exp(A * t_K * t_K + B * t_K + C + D / t_K);
  const double t = t_K - 273.15;
  const double f = alpha + beta * p + gamma * t * t;
  const double xv = h * f * psv / p;
  const double Z = 1.0 - p / t_K * (a0 + a1 * t + a2 * t * t + (b0 + b1 * t) * xv + (c0 + c1 * t) * xv * xv) +
                   p * p / (t_K * t_K) * (d + e * xv * xv);
  return p * Ma / (Z * R * t_K) * (1.0 - xv * (1.0 - Mv / Ma));
}

}  // namespace

TEST(Humidity, SaturationVapourPressureMatchesIapws) {
  // Buck (1996) is stated to 0.05% against IAPWS over 0..50 C.
  const auto at300 = hum::SaturationVapourPressure_Pa(300.0);
  ASSERT_TRUE(at300.ok());
  EXPECT_NEAR(*at300 / 3536.58941 - 1.0, 0.0, 5e-4);
  const auto triple = hum::SaturationVapourPressure_Pa(273.16);
  ASSERT_TRUE(triple.ok());
  EXPECT_NEAR(*triple / 611.657 - 1.0, 0.0, 5e-4);
}

TEST(Humidity, SaturationVapourPressureMatchesPublishedTable) {
  // [WPVT] deg C, kPa.
  const double rows[][2] = {{5, 0.8726},  {10, 1.2281}, {15, 1.7056}, {20, 2.3388}, {25, 3.1690},
                            {30, 4.2455}, {35, 5.6267}, {40, 7.3814}, {45, 9.5898}, {50, 12.3440}};
  for (const auto& r : rows) {
    const auto ew = hum::SaturationVapourPressure_Pa(r[0] + 273.15);
    ASSERT_TRUE(ew.ok());
    EXPECT_NEAR(*ew / (r[1] * 1000.0) - 1.0, 0.0, 1e-3) << r[0] << " C";
  }
  // Float build within 1e-5 relative of double.
  for (double t = 233.15; t <= 323.15; t += 5.0) {
    const auto d = hum::SaturationVapourPressure_Pa(t);
    const auto f = hum::SaturationVapourPressure_Pa(static_cast<float>(t));
    ASSERT_TRUE(d.ok() && f.ok());
    EXPECT_NEAR(*f / *d - 1.0, 0.0, 1e-5) << t;
  }
}

TEST(Humidity, MoistDensityMatchesCipm2007) {
  for (double t_c : {15.0, 20.0, 25.0, 27.0}) {
    for (double rh : {0.0, 30.0, 60.0, 90.0, 100.0}) {
      for (double p : {60000.0, 80000.0, 101325.0, 110000.0}) {
        const double t_K = t_c + 273.15;
        const auto e = hum::VapourPressure_Pa(p, t_K, rh);
        ASSERT_TRUE(e.ok());
        const auto rho = hum::MoistAirDensity_kgpm3(p, t_K, *e);
        ASSERT_TRUE(rho.ok());
        EXPECT_NEAR(*rho / CipmDensity(p, t_K, rh / 100.0) - 1.0, 0.0, 6e-4)
            << t_c << " C " << rh << " % " << p;
      }
    }
  }
}

TEST(Humidity, VirtualTemperatureGivesMoistDensity) {
  // Definition of Tv: dry air at Tv has the moist density at the same pressure.
  const double p = 90000.0, t = 305.0;
  const auto e = hum::VapourPressure_Pa(p, t, 80.0);
  ASSERT_TRUE(e.ok());
  const auto tv = hum::VirtualTemperature_K(p, t, *e);
  const auto rho = hum::MoistAirDensity_kgpm3(p, t, *e);
  ASSERT_TRUE(tv.ok() && rho.ok());
  EXPECT_NEAR(p / (hum::kRDry_JpkgK * *tv), *rho, 1e-12);
  // Textbook approximation Tv ~ T (1 + 0.608 q), q specific humidity: agrees to 0.01 K here.
  const double q = hum::kEpsilon * *e / (p - (1.0 - hum::kEpsilon) * *e);
  EXPECT_NEAR(*tv, t * (1.0 + 0.608 * q), 0.02);
  EXPECT_GT(*tv, t);
}

TEST(Humidity, AirDataUsesHumidDensity) {
  // 35 C, 90 % RH at sea level: TAS at the same Mach scales with sqrt(p/rho), so humid/dry TAS must equal
  // sqrt(rho_dry / rho_humid) from [CIPM] (to the 0.05% that separates an ideal mixture from CIPM).
  tn::math::air::AirDataInput<double> in{};
  in.static_Pa = 101325.0;
  in.diff_Pa = 2000.0;
  in.temperature_K = 308.15;
  const auto dry = tn::math::air::ComputeAirData(in, tn::math::air::AirDataParams<double>{});
  in.has_rh = true;
  in.rh_pct = 90.0;
  const auto wet = tn::math::air::ComputeAirData(in, tn::math::air::AirDataParams<double>{});
  ASSERT_TRUE(dry.ok() && wet.ok());
  EXPECT_NEAR(wet->tas_mps / dry->tas_mps,
              std::sqrt(CipmDensity(101325.0, 308.15, 0.0) / CipmDensity(101325.0, 308.15, 0.9)), 3e-4);
  EXPECT_NEAR(wet->rho_kgpm3 / CipmDensity(101325.0, 308.15, 0.9) - 1.0, 0.0, 6e-4);
  EXPECT_GT(wet->density_alt_m, dry->density_alt_m + 100.0);  // humid air is lighter: higher density altitude
  EXPECT_NEAR(wet->density_alt_dry_m, dry->density_alt_m, 1e-9);
  EXPECT_EQ(wet->cas_mps, dry->cas_mps);  // CAS is a function of qc only
  EXPECT_TRUE(dry->warnings & tn::math::air::kWarnHumidityUnknown);
  EXPECT_FALSE(wet->warnings & tn::math::air::kWarnHumidityUnknown);
}

TEST(Humidity, RejectsBadInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(hum::SaturationVapourPressure_Pa(nan).error(), hum::HumidityError::kNotFinite);
  EXPECT_EQ(hum::SaturationVapourPressure_Pa(100.0).error(), hum::HumidityError::kTemperatureOutOfRange);
  EXPECT_EQ(hum::SaturationVapourPressure_Pa(400.0).error(), hum::HumidityError::kTemperatureOutOfRange);
  EXPECT_EQ(hum::VapourPressure_Pa(101325.0, 300.0, 100.5).error(), hum::HumidityError::kHumidityOutOfRange);
  EXPECT_EQ(hum::VapourPressure_Pa(101325.0, 300.0, -1.0).error(), hum::HumidityError::kHumidityOutOfRange);
  EXPECT_EQ(hum::VapourPressure_Pa(101325.0, 300.0, nan).error(), hum::HumidityError::kNotFinite);
  EXPECT_EQ(hum::VapourPressure_Pa(0.0, 300.0, 50.0).error(), hum::HumidityError::kPressureOutOfRange);
  // Saturated at 60 C needs p > 20 kPa: at 10 kPa the "air" would be boiling.
  EXPECT_EQ(hum::VapourPressure_Pa(10000.0, 333.15, 100.0).error(), hum::HumidityError::kPressureOutOfRange);
  EXPECT_EQ(hum::MoistAirDensity_kgpm3(1000.0, 300.0, 2000.0).error(),
            hum::HumidityError::kPressureOutOfRange);
  EXPECT_EQ(hum::MoistAirDensity_kgpm3(1000.0, -3.0, 20.0).error(),
            hum::HumidityError::kTemperatureOutOfRange);
  EXPECT_EQ(hum::VirtualTemperature_K(1000.0, 300.0, -1.0).error(), hum::HumidityError::kPressureOutOfRange);
}
