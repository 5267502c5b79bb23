#include "math/atmosphere.hpp"

#include <cmath>

#include "math/numeric.hpp"

namespace tn::math::atmosphere {
namespace {

// 1976 model Table 4: base geopotential height, lapse rate and base temperature of the seven layers, and the
// base pressures that follow from eq. 33a/33b with the constants above (they match the document's Table 4
// values 101325, 22632.06, 5474.889, 868.0187, 110.9063, 66.93887, 3.956420 Pa).
struct Layer {
  double h_base_m;
  double lapse_Kpm;
  double t_base_K;
  double p_base_Pa;
};
constexpr int kLayerCount = 7;
constexpr Layer kLayers[kLayerCount] = {
    {0.0, -6.5e-3, 288.15, 101325.0},
    {11000.0, 0.0, 216.65, 22632.063973462910},
    {20000.0, 1.0e-3, 216.65, 5474.8886696777740},
    {32000.0, 2.8e-3, 228.65, 868.01868475522780},
    {47000.0, 0.0, 270.65, 110.90630555496590},
    {51000.0, -2.8e-3, 270.65, 66.938873118687270},
    {71000.0, -2.0e-3, 214.65, 3.9564204280407250},
};
// Pressure at kMaxGeopotential_m and at kMinGeopotential_m (layer 0 extended downwards).
constexpr double kPressureAtTop_Pa = 0.37338358997621530;

// Layer index for a geopotential height inside the model range.
template <typename T>
int LayerFor(T h_m) {
  int i = 0;
  while (i + 1 < kLayerCount && h_m >= static_cast<T>(kLayers[i + 1].h_base_m)) ++i;
  return i;
}

template <typename T>
T GOverR() {
  return static_cast<T>(kG0_mps2 / kRAir_JpkgK);
}

template <typename T>
T PressureInLayer(const Layer& l, T h_m, T t_K) {
  const T dh = h_m - static_cast<T>(l.h_base_m);
  if (l.lapse_Kpm == 0.0) {
    return static_cast<T>(l.p_base_Pa) * std::exp(-GOverR<T>() * dh / static_cast<T>(l.t_base_K));
  }
  const T exponent = GOverR<T>() / static_cast<T>(l.lapse_Kpm);
  return static_cast<T>(l.p_base_Pa) * std::pow(static_cast<T>(l.t_base_K) / t_K, exponent);
}

}  // namespace

template <typename T>
Result<AtmosphereState<T>, AtmosphereError> StandardAtmosphere(T h_geopotential_m) {
  if (!AllFinite(h_geopotential_m)) return AtmosphereError::kNotFinite;
  if (h_geopotential_m < static_cast<T>(kMinGeopotential_m) ||
      h_geopotential_m > static_cast<T>(kMaxGeopotential_m)) {
    return AtmosphereError::kOutOfRange;
  }
  const Layer& l = kLayers[LayerFor(h_geopotential_m)];
  AtmosphereState<T> s{};
  s.temperature_K = static_cast<T>(l.t_base_K) +
                    static_cast<T>(l.lapse_Kpm) * (h_geopotential_m - static_cast<T>(l.h_base_m));
  s.pressure_Pa = PressureInLayer(l, h_geopotential_m, s.temperature_K);
  s.density_kgpm3 = s.pressure_Pa / (static_cast<T>(kRAir_JpkgK) * s.temperature_K);
  s.speed_of_sound_mps = std::sqrt(static_cast<T>(kGamma * kRAir_JpkgK) * s.temperature_K);
  return s;
}

template <typename T>
T GeopotentialFromGeometric_m(T z_geometric_m) {
  const T r0 = static_cast<T>(kEarthRadius_m);
  return r0 * z_geometric_m / (r0 + z_geometric_m);
}

template <typename T>
T GeometricFromGeopotential_m(T h_geopotential_m) {
  const T r0 = static_cast<T>(kEarthRadius_m);
  return r0 * h_geopotential_m / (r0 - h_geopotential_m);
}

template <typename T>
Result<T, AtmosphereError> PressureAltitude_m(T pressure_Pa) {
  if (!AllFinite(pressure_Pa)) return AtmosphereError::kNotFinite;
  if (!(pressure_Pa > T(0))) return AtmosphereError::kOutOfRange;
  // Pressure falls monotonically with height; find the layer whose base pressure is just above p.
  int i = 0;
  while (i + 1 < kLayerCount && pressure_Pa <= static_cast<T>(kLayers[i + 1].p_base_Pa)) ++i;
  const Layer& l = kLayers[i];
  if (i == kLayerCount - 1 && pressure_Pa < static_cast<T>(kPressureAtTop_Pa))
    return AtmosphereError::kOutOfRange;
  const T ratio = pressure_Pa / static_cast<T>(l.p_base_Pa);
  T h_m;
  if (l.lapse_Kpm == 0.0) {
    h_m = static_cast<T>(l.h_base_m) - static_cast<T>(l.t_base_K) / GOverR<T>() * std::log(ratio);
  } else {
    // T/Tb = ratio^(-L R / g0)  =>  H = Hb + Tb/L ((p/pb)^(-L R/g0) - 1); expm1/log form keeps float
    // precision.
    const T k = -static_cast<T>(l.lapse_Kpm) / GOverR<T>();
    h_m = static_cast<T>(l.h_base_m) +
          static_cast<T>(l.t_base_K) / static_cast<T>(l.lapse_Kpm) * std::expm1(k * std::log(ratio));
  }
  if (h_m < static_cast<T>(kMinGeopotential_m)) return AtmosphereError::kOutOfRange;
  return h_m;
}

template <typename T>
Result<T, AtmosphereError> BaroAltitude_m(T pressure_Pa, T qnh_Pa) {
  const Result<T, AtmosphereError> h = PressureAltitude_m(pressure_Pa);
  if (!h.ok()) return h.error();
  const Result<T, AtmosphereError> h_qnh = PressureAltitude_m(qnh_Pa);
  if (!h_qnh.ok()) return h_qnh.error();
  return *h - *h_qnh;
}

template <typename T>
Result<T, AtmosphereError> DensityAltitude_m(T density_kgpm3) {
  if (!AllFinite(density_kgpm3)) return AtmosphereError::kNotFinite;
  if (!(density_kgpm3 > T(0))) return AtmosphereError::kOutOfRange;
  const T r = static_cast<T>(kRAir_JpkgK);
  // Density also falls monotonically with height (in every layer the lapse rate is far below the
  // autoconvective limit g0/R), so the same layer search works on the base densities.
  int i = 0;
  while (i + 1 < kLayerCount && density_kgpm3 <= static_cast<T>(kLayers[i + 1].p_base_Pa /
                                                                (kRAir_JpkgK * kLayers[i + 1].t_base_K))) {
    ++i;
  }
  const Layer& l = kLayers[i];
  const T rho_base = static_cast<T>(l.p_base_Pa) / (r * static_cast<T>(l.t_base_K));
  const T ratio = density_kgpm3 / rho_base;
  T h_m;
  if (l.lapse_Kpm == 0.0) {
    h_m = static_cast<T>(l.h_base_m) - static_cast<T>(l.t_base_K) / GOverR<T>() * std::log(ratio);
  } else {
    // rho/rho_b = (T/Tb)^-(g0/(R L) + 1)
    const T n = GOverR<T>() / static_cast<T>(l.lapse_Kpm) + T(1);
    h_m = static_cast<T>(l.h_base_m) +
          static_cast<T>(l.t_base_K) / static_cast<T>(l.lapse_Kpm) * std::expm1(-std::log(ratio) / n);
  }
  if (h_m < static_cast<T>(kMinGeopotential_m) || h_m > static_cast<T>(kMaxGeopotential_m)) {
    return AtmosphereError::kOutOfRange;
  }
  return h_m;
}

#define TN_ATMOSPHERE_INSTANTIATE(T)                                             \
  template Result<AtmosphereState<T>, AtmosphereError> StandardAtmosphere<T>(T); \
  template T GeopotentialFromGeometric_m<T>(T);                                  \
  template T GeometricFromGeopotential_m<T>(T);                                  \
  template Result<T, AtmosphereError> PressureAltitude_m<T>(T);                  \
  template Result<T, AtmosphereError> BaroAltitude_m<T>(T, T);                   \
  template Result<T, AtmosphereError> DensityAltitude_m<T>(T);

TN_ATMOSPHERE_INSTANTIATE(float)
TN_ATMOSPHERE_INSTANTIATE(double)
#undef TN_ATMOSPHERE_INSTANTIATE

}  // namespace tn::math::atmosphere
