// Test support (header only): an independent reference implementation of the magnetic models for the tests,
// built from GeographicLib::MagneticModel (its own geodetic->geocentric conversion, Clenshaw summation and
// rotation to the local frame). GeographicLib ships without model data here, so this parses the published
// WMM2025.COF / IGRF14.SHC files itself (not via the project's generator) and writes them in GeographicLib's
// magnetic-model format: a text metadata file `<name>.wmm` ("WMMF-2", "key value" lines: Name, Epoch,
// DeltaEpoch, NumModels, NumConstants, Radius, Normalization, ID) and a binary `<name>.wmm.cof` (8-byte ID,
// then NumModels+1 coefficient sets, each: int32 N, int32 M, then the cosine coefficients C(n,m) and the sine
// coefficients S(n,m), m >= 1, as little-endian doubles in column-major order m = 0..M, n = m..N). See
// GeographicLib's manual, "Magnetic models", and SphericalEngine::coeff::readcoeffs.
#pragma once

#include <GeographicLib/MagneticModel.hpp>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace tn_test {

struct ShCoeffs {  // one coefficient set, degree n_max, indexed [n][m]
  int n_max = 0;
  std::vector<std::vector<double>> g, h;
  explicit ShCoeffs(int n = 0) : n_max(n), g(n + 1, std::vector<double>(n + 1, 0.0)), h(g) {}
};

inline void WriteSet(std::ofstream& out, const ShCoeffs& c) {
  const int32_t nm[2] = {c.n_max, c.n_max};
  out.write(reinterpret_cast<const char*>(nm), sizeof(nm));
  for (int m = 0; m <= c.n_max; ++m)
    for (int n = m; n <= c.n_max; ++n) out.write(reinterpret_cast<const char*>(&c.g[n][m]), sizeof(double));
  for (int m = 1; m <= c.n_max; ++m)
    for (int n = m; n <= c.n_max; ++n) out.write(reinterpret_cast<const char*>(&c.h[n][m]), sizeof(double));
}

inline bool WriteModel(const std::string& dir, const std::string& name, const std::string& id8, double epoch,
                       double delta_epoch, const std::vector<ShCoeffs>& sets) {
  {
    std::ofstream meta(dir + "/" + name + ".wmm");
    meta << "WMMF-2\nName " << name << "\nDescription test conversion\nReleaseDate 2024-11-13\n"
         << "Radius 6371200\nType Linear\nEpoch " << epoch << "\nDeltaEpoch " << delta_epoch << "\nNumModels "
         << (sets.size() - 1) << "\nNumConstants 0\nNormalization Schmidt\nByteOrder Little\nID " << id8
         << "\n";
    if (!meta.good()) return false;
  }
  std::ofstream cof(dir + "/" + name + ".wmm.cof", std::ios::binary);
  cof.write(id8.data(), 8);
  for (const ShCoeffs& s : sets) WriteSet(cof, s);
  return cof.good();
}

/// WMM2025: set 0 = main field at 2025.0, set 1 = secular variation (GeographicLib's WMM layout).
inline std::unique_ptr<GeographicLib::MagneticModel> MakeWmmOracle(const std::string& cof_path,
                                                                   const std::string& dir) {
  std::ifstream in(cof_path);
  std::string line;
  std::getline(in, line);  // header: epoch, name, date
  ShCoeffs main(12), sv(12);
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.rfind("9999", 0) == 0) break;
    std::istringstream ss(line);
    int n, m;
    double g, h, gd, hd;
    if (!(ss >> n >> m >> g >> h >> gd >> hd) || n < 1 || n > 12 || m < 0 || m > n) return nullptr;
    main.g[n][m] = g;
    main.h[n][m] = h;
    sv.g[n][m] = gd;
    sv.h[n][m] = hd;
    ++rows;
  }
  if (rows != 90) return nullptr;
  if (!WriteModel(dir, "wmm2025t", "WMM2025A", 2025.0, 1.0, {main, sv})) return nullptr;
  return std::make_unique<GeographicLib::MagneticModel>("wmm2025t", dir);
}

/// IGRF-14: sets at 1900, 1905, ..., 2025 (26 sets, interpolated linearly), then the 2025-2030 secular
/// variation (v2030 - v2025) / 5 as the last set (GeographicLib's IGRF layout).
inline std::unique_ptr<GeographicLib::MagneticModel> MakeIgrfOracle(const std::string& shc_path,
                                                                    const std::string& dir) {
  std::ifstream in(shc_path);
  std::string line;
  int header = 0, n_max = 0, n_times = 0;
  std::vector<ShCoeffs> epochs;
  int prev_n = -1, prev_m = -1, rows = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    if (header == 0) {
      int n_min;
      ss >> n_min >> n_max >> n_times;
      epochs.assign(n_times, ShCoeffs(n_max));
      header = 1;
      continue;
    }
    if (header == 1) {  // the epoch line
      header = 2;
      continue;
    }
    int n, m;
    ss >> n >> m;
    const bool is_h = (n == prev_n && m == prev_m);
    for (int k = 0; k < n_times; ++k) {
      double v;
      if (!(ss >> v)) return nullptr;
      (is_h ? epochs[k].h : epochs[k].g)[n][m] = v;
    }
    prev_n = n;
    prev_m = m;
    ++rows;
  }
  if (rows != n_max * (n_max + 2) || n_times != 27) return nullptr;
  std::vector<ShCoeffs> sets(epochs.begin(), epochs.end() - 1);
  ShCoeffs sv(n_max);
  for (int n = 1; n <= n_max; ++n)
    for (int m = 0; m <= n; ++m) {
      sv.g[n][m] = (epochs[26].g[n][m] - epochs[25].g[n][m]) / 5.0;
      sv.h[n][m] = (epochs[26].h[n][m] - epochs[25].h[n][m]) / 5.0;
    }
  sets.push_back(sv);
  if (!WriteModel(dir, "igrf14t", "IGRF14-A", 1900.0, 5.0, sets)) return nullptr;
  return std::make_unique<GeographicLib::MagneticModel>("igrf14t", dir);
}

/// Field in NED (nT) and its rate from a GeographicLib model (which returns east, north, up).
struct OracleField {
  double x, y, z, xd, yd, zd;
};
inline OracleField EvalOracle(const GeographicLib::MagneticModel& mm, double year, double lat_deg,
                              double lon_deg, double h_m) {
  double be, bn, bu, bet, bnt, but;
  mm(year, lat_deg, lon_deg, h_m, be, bn, bu, bet, bnt, but);
  return {bn, be, -bu, bnt, bet, -but};
}

}  // namespace tn_test
