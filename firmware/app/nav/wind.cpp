// The wind's direction and speed from the navigation state (air_fusion.hpp). In a file of their own, without
// the settings code, so that host code reading a NavState (the panel, its fuzz target) links them alone.
#include <cmath>

#include "firmware/app/nav/air_fusion.hpp"
#include "math/units.hpp"

namespace tn::app::nav {

float WindFromDeg(const NavState& s) {
  float d = std::atan2(-s.wind_ned_mps[1], -s.wind_ned_mps[0]) * math::kDegPerRadF;
  if (d < 0.0f) d += 360.0f;
  return d >= 360.0f ? 0.0f : d;
}

float WindSpeed_mps(const NavState& s) { return std::hypot(s.wind_ned_mps[0], s.wind_ned_mps[1]); }

}  // namespace tn::app::nav
