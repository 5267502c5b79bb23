// Air-data computer against published tables, not against its own formulas.
//
// Sources:
//  [ISEN] Isentropic (Saint-Venant) flow table for gamma = 1.4, M vs p/p0 (static over total pressure) and
//  T/T0:
//         C. Matthews, "Aeronautical Engineer's Data Book", Butterworth-Heinemann, Appendix 4, Table A4.1
//         "Subsonic flow (isentropic flow, gamma = 7/5)". Rows 0.50..0.64 and 0.82..0.90 agree digit for
//         digit with the "Compressible Flow Tables for an Ideal Gas with k = 1.4", Table A.1 of a
//         fluid-mechanics textbook appendix, and with NACA TN 1592 (Burcher, "Compressible flow tables for
//         air", 1948). Values are rounded to 4 decimals, which limits the reference Mach to +-0.5e-4 /
//         |d(p/p0)/dM| (<= 1e-4 for M >= 0.5).
//  [US76] U.S. Standard Atmosphere 1976 rows (tests/data/atmosphere/us1976_table.csv): p, T, a at 0 and 11
//  km. [RP1046] Kevin Horton's ASI calibration table (vansairforce.net thread "Errors in Kitplanes 'How fast
//  is fast'",
//         2007), CAS in knots vs water-manometer height in mm H2O, computed with the constants of NASA
//         RP-1046 (Gracey 1980) Tables A19/A27: p0 = 10350.8 mm H2O (20 C water), a0 = 661.48 kt. Heights
//         rounded to 0.1 mm.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "math/air_data.hpp"
#include "math/atmosphere.hpp"

namespace air = tn::math::air;

namespace {

constexpr double kKtPerMps = 3600.0 / 1852.0;
// [US76] sea level and 11 km geopotential rows.
constexpr double kP0_Pa = 101325.0;
constexpr double kT0_K = 288.15;
constexpr double kA0_mps = 340.294;
constexpr double kP11_Pa = 22632.0;
constexpr double kT11_K = 216.65;
constexpr double kA11_mps = 295.069;

struct IsenRow {
  double mach, p_over_p0, t_over_t0;
};
// [ISEN] Table A4.1 (and the textbook table for the rows it shares).
constexpr IsenRow kIsen[] = {
    {0.05, 0.9983, 0.9995}, {0.10, 0.9930, 0.9980}, {0.15, 0.9844, 0.9955}, {0.20, 0.9725, 0.9921},
    {0.24, 0.9607, 0.9886}, {0.50, 0.8430, 0.9524}, {0.52, 0.8317, 0.9487}, {0.54, 0.8201, 0.9449},
    {0.56, 0.8082, 0.9410}, {0.58, 0.7962, 0.9370}, {0.60, 0.7840, 0.9328}, {0.62, 0.7716, 0.9286},
    {0.64, 0.7591, 0.9243}, {0.82, 0.6430, 0.8815}, {0.84, 0.6300, 0.8763}, {0.86, 0.6170, 0.8711},
    {0.87, 0.6106, 0.8685}, {0.88, 0.6041, 0.8659}, {0.89, 0.5977, 0.8632}, {0.90, 0.5913, 0.8606},
    {0.92, 0.5785, 0.8552}, {0.94, 0.5658, 0.8498}, {0.96, 0.5532, 0.8444}, {0.98, 0.5407, 0.8389},
};

air::AirDataInput<double> Input(double p_Pa, double qc_Pa, double t_K) {
  air::AirDataInput<double> in{};
  in.static_Pa = p_Pa;
  in.diff_Pa = qc_Pa;
  in.temperature_K = t_K;
  return in;
}

}  // namespace

TEST(AirData, MachMatchesIsentropicTable) {
  for (const IsenRow& r : kIsen) {
    for (double p : {kP0_Pa, kP11_Pa, 50000.0}) {
      const double qc = p * (1.0 / r.p_over_p0 - 1.0);
      EXPECT_NEAR(air::MachFromQc(qc, p), r.mach, 1e-3) << "M " << r.mach << " p " << p;
    }
  }
}

TEST(AirData, SeaLevelCasAndTasMatchIsentropicTableWithinTenthKnot) {
  // At ISA sea level CAS = TAS = M a0. The table's rounding allows 0.1 kt from M = 0.5 up.
  for (const IsenRow& r : kIsen) {
    if (r.mach < 0.5) continue;
    const double qc = kP0_Pa * (1.0 / r.p_over_p0 - 1.0);
    const auto out = air::ComputeAirData(Input(kP0_Pa, qc, kT0_K), air::AirDataParams<double>{});
    ASSERT_TRUE(out.ok()) << r.mach;
    const double ref_kt = r.mach * kA0_mps * kKtPerMps;
    EXPECT_NEAR(out->cas_mps * kKtPerMps, ref_kt, 0.1) << "M " << r.mach;
    EXPECT_NEAR(out->tas_mps * kKtPerMps, ref_kt, 0.1) << "M " << r.mach;
    EXPECT_NEAR(out->eas_mps * kKtPerMps, ref_kt, 0.1) << "M " << r.mach;
    EXPECT_NEAR(out->mach, r.mach, 1e-3);
    EXPECT_TRUE(out->airspeed_valid);
  }
}

TEST(AirData, TasAndMachAt11kmMatchTables) {
  // [ISEN] Mach at [US76] 11 km: TAS = M a(11 km) with a from the 1976 table.
  for (const IsenRow& r : kIsen) {
    const double qc = kP11_Pa * (1.0 / r.p_over_p0 - 1.0);
    const auto out = air::ComputeAirData(Input(kP11_Pa, qc, kT11_K), air::AirDataParams<double>{});
    ASSERT_TRUE(out.ok()) << r.mach;
    EXPECT_NEAR(out->mach, r.mach, 1e-3);
    // Table rounding (see [ISEN]): 0.5e-4 in p/p0 is 0.5e-4 / |d(p/p0)/dM| in M, |d(p/p0)/dM| ~ 1.4 M p/p0.
    const double rounding_kt = 0.5e-4 / (1.4 * r.mach * r.p_over_p0) * kA11_mps * kKtPerMps;
    const double tol_kt = r.mach >= 0.5 ? 0.1 : 0.02 + 1.2 * rounding_kt;
    EXPECT_NEAR(out->tas_mps * kKtPerMps, r.mach * kA11_mps * kKtPerMps, tol_kt) << "M " << r.mach;
    EXPECT_NEAR(out->pressure_alt_m, 11000.0, 0.5);
    // Density altitude of standard air at 11 km is 11 km.
    EXPECT_NEAR(out->density_alt_m, 11000.0, 1.0);
    // EAS = TAS sqrt(rho/rho0): with table density ratio 0.363918/1.225.
    EXPECT_NEAR(out->eas_mps / out->tas_mps, std::sqrt(0.363918 / 1.225), 1e-4);
  }
}

TEST(AirData, LowSpeedCasMatchesManometerTable) {
  // [RP1046] rows: knots, mm H2O.
  const double rows[][2] = {{30, 14.9},  {35, 20.3},  {40, 26.5},  {45, 33.6}, {50, 41.5},
                            {55, 50.2},  {60, 59.7},  {65, 70.1},  {70, 81.4}, {75, 93.4},
                            {80, 106.4}, {85, 120.1}, {90, 134.8}, {95, 150.2}};
  for (const auto& r : rows) {
    const double qc = r[1] / 10350.8 * kP0_Pa;
    EXPECT_NEAR(air::CasFromQc_mps(qc) * kKtPerMps, r[0], 0.1) << r[0] << " kt";
    // CAS does not depend on altitude or temperature.
    const auto out = air::ComputeAirData(Input(70000.0, qc, 250.0), air::AirDataParams<double>{});
    ASSERT_TRUE(out.ok());
    EXPECT_NEAR(out->cas_mps * kKtPerMps, r[0], 0.1);
  }
}

TEST(AirData, OatFromTotalTemperatureMatchesIsentropicTable) {
  // [ISEN] T/T0 column: a perfect stagnation probe (r = 1) reads T0 = T / (T/T0).
  for (const IsenRow& r : kIsen) {
    const double qc = kP11_Pa * (1.0 / r.p_over_p0 - 1.0);
    air::AirDataInput<double> in = Input(kP11_Pa, qc, kT11_K / r.t_over_t0);
    in.temperature_is_total = true;
    const auto out = air::ComputeAirData(in, air::AirDataParams<double>{});
    ASSERT_TRUE(out.ok());
    EXPECT_NEAR(out->oat_K, kT11_K, 0.05) << "M " << r.mach;  // table rounding 0.5e-4 of ~250 K = 0.013 K
  }
  // Recovery factor r: probe reads T (1 + r 0.2 M^2); with r = 0 the probe reads static temperature.
  air::AirDataParams<double> p0;
  p0.recovery_factor = 0.0;
  air::AirDataInput<double> in = Input(kP11_Pa, kP11_Pa * (1.0 / 0.8430 - 1.0), 230.0);
  in.temperature_is_total = true;
  const auto out = air::ComputeAirData(in, p0);
  ASSERT_TRUE(out.ok());
  EXPECT_DOUBLE_EQ(out->oat_K, 230.0);
  // r = 0.8 at M 0.5 (NASA RP-1046 gives 0.75..1.0 for typical probes): T = TAT / (1 + 0.8 * 0.2 * 0.25).
  p0.recovery_factor = 0.8;
  const auto out2 = air::ComputeAirData(in, p0);
  ASSERT_TRUE(out2.ok());
  EXPECT_NEAR(out2->oat_K, 230.0 / 1.04, 0.02);
}

TEST(AirData, AltitudesFromStandardAtmosphere) {
  // [US76] 1000 m geometric row: 89876.3 Pa, 281.651 K, 1.11166 kg/m^3, H = 999.84 m geopotential.
  const double h_1000 = 6356766.0 * 1000.0 / (6356766.0 + 1000.0);
  air::AirDataInput<double> in = Input(89876.3, 0.0, 281.651);
  const auto out = air::ComputeAirData(in, air::AirDataParams<double>{});
  ASSERT_TRUE(out.ok());
  EXPECT_NEAR(out->pressure_alt_m, h_1000, 0.5);
  EXPECT_NEAR(out->baro_alt_m, h_1000, 0.5);
  EXPECT_NEAR(out->density_alt_m, h_1000, 1.0);
  EXPECT_NEAR(out->rho_kgpm3, 1.11166, 1.11166e-4);
  // QNH = the [US76] -2500 m row pressure is outside settings; use 1000 m row as the "ground" pressure: the
  // 2000 m row then reads H(2000) - H(1000).
  in = Input(79501.4, 0.0, 275.154);
  in.qnh_Pa = 89876.3;
  const auto out2 = air::ComputeAirData(in, air::AirDataParams<double>{});
  ASSERT_TRUE(out2.ok());
  EXPECT_NEAR(out2->baro_alt_m, 6356766.0 * 2000.0 / (6356766.0 + 2000.0) - h_1000, 0.5);
  // Hot day: at the 1000 m pressure but 30 K warmer the density altitude is higher than the pressure
  // altitude.
  const auto hot = air::ComputeAirData(Input(89876.3, 0.0, 311.651), air::AirDataParams<double>{});
  ASSERT_TRUE(hot.ok());
  EXPECT_GT(hot->density_alt_m, hot->pressure_alt_m + 900.0);
}

TEST(AirData, NegativeAndSmallQcNeverNaN) {
  air::AirDataParams<double> params;
  params.min_qc_Pa = 10.0;
  for (double qc : {-500.0, -1.0, -1e-9, 0.0, 5.0, 9.99}) {
    const auto out = air::ComputeAirData(Input(kP0_Pa, qc, kT0_K), params);
    ASSERT_TRUE(out.ok()) << qc;
    EXPECT_FALSE(out->airspeed_valid) << qc;
    EXPECT_TRUE(out->warnings & air::kWarnAirspeedBelowMinimum);
    EXPECT_EQ(qc < 0.0, (out->warnings & air::kWarnNegativeDiffPressure) != 0) << qc;
    for (double v : {out->ias_mps, out->cas_mps, out->eas_mps, out->tas_mps, out->mach}) {
      EXPECT_FALSE(std::isnan(v));
      EXPECT_EQ(v, 0.0);
    }
    EXPECT_NEAR(out->pressure_alt_m, 0.0, 0.01);
  }
  // The free functions clamp too.
  EXPECT_EQ(air::CasFromQc_mps(-3.0), 0.0);
  EXPECT_EQ(air::MachFromQc(-3.0f, 101325.0f), 0.0f);
  const auto ok = air::ComputeAirData(Input(kP0_Pa, 10.0, kT0_K), params);
  ASSERT_TRUE(ok.ok());
  EXPECT_TRUE(ok->airspeed_valid);
}

TEST(AirData, RejectsSupersonicQc) {
  // [ISEN] M = 1.00: p/p0 = 0.5283 (Table A4.2 first row) -> qc/p = 0.8929.
  const auto sonic = air::ComputeAirData(Input(kP11_Pa, kP11_Pa * (1.0 / 0.5283 - 1.0), kT11_K),
                                         air::AirDataParams<double>{});
  ASSERT_FALSE(sonic.ok());
  EXPECT_EQ(sonic.error(), air::AirDataError::kSupersonic);
  // M 0.98 passes with the default max_mach 0.99.
  EXPECT_TRUE(air::ComputeAirData(Input(kP11_Pa, kP11_Pa * (1.0 / 0.5407 - 1.0), kT11_K),
                                  air::AirDataParams<double>{})
                  .ok());
}

TEST(AirData, RejectsBadInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const air::AirDataParams<double> params;
  EXPECT_EQ(air::ComputeAirData(Input(nan, 100, 288), params).error(), air::AirDataError::kNotFinite);
  EXPECT_EQ(air::ComputeAirData(Input(kP0_Pa, nan, 288), params).error(), air::AirDataError::kNotFinite);
  EXPECT_EQ(air::ComputeAirData(Input(kP0_Pa, 100, nan), params).error(), air::AirDataError::kNotFinite);
  EXPECT_EQ(air::ComputeAirData(Input(0.0, 100, 288), params).error(),
            air::AirDataError::kStaticPressureOutOfRange);
  EXPECT_EQ(air::ComputeAirData(Input(-5.0, 100, 288), params).error(),
            air::AirDataError::kStaticPressureOutOfRange);
  EXPECT_EQ(air::ComputeAirData(Input(kP0_Pa, 100, 20.0), params).error(),
            air::AirDataError::kTemperatureOutOfRange);
  air::AirDataInput<double> in = Input(kP0_Pa, 100, 288);
  in.has_rh = true;
  in.rh_pct = 101.0;
  EXPECT_EQ(air::ComputeAirData(in, params).error(), air::AirDataError::kHumidityOutOfRange);
  in.rh_pct = -0.5;
  EXPECT_EQ(air::ComputeAirData(in, params).error(), air::AirDataError::kHumidityOutOfRange);
  in.rh_pct = nan;
  EXPECT_EQ(air::ComputeAirData(in, params).error(), air::AirDataError::kNotFinite);
  in = Input(kP0_Pa, 100, 288);
  in.qnh_Pa = 50000.0;
  EXPECT_EQ(air::ComputeAirData(in, params).error(), air::AirDataError::kQnhOutOfRange);
  air::AirDataParams<double> bad;
  bad.recovery_factor = 1.5;
  EXPECT_EQ(air::ComputeAirData(Input(kP0_Pa, 100, 288), bad).error(), air::AirDataError::kBadParams);
  air::PositionErrorTable<double> table{};
  table.count = 2;
  table.ias_mps[0] = 50.0;
  table.ias_mps[1] = 40.0;  // not increasing
  bad = air::AirDataParams<double>{};
  bad.position_error = &table;
  EXPECT_EQ(air::ComputeAirData(Input(kP0_Pa, 100, 288), bad).error(),
            air::AirDataError::kBadPositionErrorTable);
  for (int e = 1; e <= 8; ++e) {
    EXPECT_GT(std::string(air::AirDataErrorMessage(static_cast<air::AirDataError>(e))).size(), 10u);
  }
}

TEST(AirData, PositionErrorTableCorrectsIasToCas) {
  // GIVEN a position-error table (CAS - IAS = +2 m/s at 30 m/s, -1 m/s at 90 m/s)
  air::PositionErrorTable<double> table{};
  table.count = 2;
  table.ias_mps[0] = 30.0;
  table.delta_mps[0] = 2.0;
  table.ias_mps[1] = 90.0;
  table.delta_mps[1] = -1.0;
  air::AirDataParams<double> params;
  params.position_error = &table;
  // WHEN qc is the [RP1046] 95 kt manometer reading at sea level (IAS = 95 kt = 48.87 m/s)
  const double qc = 150.2 / 10350.8 * kP0_Pa;
  const auto out = air::ComputeAirData(Input(kP0_Pa, qc, kT0_K), params);
  ASSERT_TRUE(out.ok());
  // THEN IAS is the table's 95 kt and CAS adds the interpolated delta 2 - 3 (48.87 - 30)/60
  const double ias = 95.0 / kKtPerMps;
  EXPECT_NEAR(out->ias_mps, ias, 0.1 / kKtPerMps);
  EXPECT_NEAR(out->cas_mps - out->ias_mps, 2.0 - 3.0 * (out->ias_mps - 30.0) / 60.0, 1e-9);
  // and at ISA sea level TAS follows CAS, not IAS (0.02 m/s: compressibility at M 0.15 is tiny).
  EXPECT_NEAR(out->tas_mps, out->cas_mps, 0.02);
  EXPECT_FALSE(out->warnings & air::kWarnPositionErrorClamped);
  // Outside the table the end value is used, with a warning.
  const auto fast = air::ComputeAirData(Input(kP0_Pa, kP0_Pa * (1.0 / 0.8430 - 1.0), kT0_K), params);
  ASSERT_TRUE(fast.ok());
  EXPECT_NEAR(fast->cas_mps - fast->ias_mps, -1.0, 1e-9);
  EXPECT_TRUE(fast->warnings & air::kWarnPositionErrorClamped);
}

TEST(AirData, FloatBuildWithinStatedToleranceOfDouble) {
  // Stated tolerance of the float (target) build against the double (host) build, over 0..20 km, Mach
  // 0.02..0.95, with and without humidity: airspeeds 1e-3 m/s, Mach 2e-6, pressure and baro altitude 0.01 m,
  // density altitude 0.02 m, density 2e-6 relative, OAT 5e-4 K (about 10x the largest difference measured on
  // a finer grid).
  int n = 0;
  for (double h = 0.0; h <= 20000.0; h += 1000.0) {
    const auto s = tn::math::atmosphere::StandardAtmosphere(h);
    ASSERT_TRUE(s.ok());
    for (double m : {0.02, 0.1, 0.3, 0.6, 0.8, 0.95}) {
      for (int humid = 0; humid < 2; ++humid) {
        const double qc = s->pressure_Pa * (std::pow(1.0 + 0.2 * m * m, 3.5) - 1.0);
        air::AirDataInput<double> d = Input(s->pressure_Pa, qc, s->temperature_K * (1.0 + 0.2 * m * m));
        d.temperature_is_total = true;
        d.has_rh = humid != 0;
        d.rh_pct = 70.0;
        d.qnh_Pa = 100500.0;
        air::AirDataInput<float> f{};
        f.static_Pa = static_cast<float>(d.static_Pa);
        f.diff_Pa = static_cast<float>(d.diff_Pa);
        f.temperature_K = static_cast<float>(d.temperature_K);
        f.temperature_is_total = true;
        f.has_rh = d.has_rh;
        f.rh_pct = 70.0f;
        f.qnh_Pa = 100500.0f;
        const auto od = air::ComputeAirData(d, air::AirDataParams<double>{});
        const auto of = air::ComputeAirData(f, air::AirDataParams<float>{});
        ASSERT_TRUE(od.ok() && of.ok()) << h << " " << m;
        EXPECT_NEAR(of->cas_mps, od->cas_mps, 1e-3) << h << " " << m;
        EXPECT_NEAR(of->tas_mps, od->tas_mps, 1e-3) << h << " " << m;
        EXPECT_NEAR(of->eas_mps, od->eas_mps, 1e-3) << h << " " << m;
        EXPECT_NEAR(of->mach, od->mach, 2e-6) << h << " " << m;
        EXPECT_NEAR(of->pressure_alt_m, od->pressure_alt_m, 0.01) << h;
        EXPECT_NEAR(of->baro_alt_m, od->baro_alt_m, 0.01) << h;
        EXPECT_NEAR(of->density_alt_m, od->density_alt_m, 0.02) << h;
        EXPECT_NEAR(of->rho_kgpm3 / od->rho_kgpm3 - 1.0, 0.0, 2e-6) << h;
        EXPECT_NEAR(of->oat_K, od->oat_K, 5e-4) << h;
        ++n;
      }
    }
  }
  EXPECT_EQ(n, 21 * 6 * 2);
}
