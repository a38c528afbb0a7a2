// Random obstacles over the drivable area of a track, from a seed.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "ramppi/sdk/philox.hpp"
#include "ramppi/sim/track.hpp"
#include "track_geometry.hpp"

namespace ramppi {

using namespace detail;

// ----- random obstacles -----

std::vector<float> random_obstacles(const Track& track, int count, float radius,
                                    unsigned long long seed, float min_spacing,
                                    float start_clearance, float lateral_margin) {
  if (count < 0) bad("the obstacle count must be >= 0");
  if (!(radius > 0)) bad("the obstacle radius must be > 0");
  if (!track.index) bad("the track has no geometry");
  if (2 * start_clearance >= track.length)
    bad(fmt::format("start_clearance_m = {} leaves no room on a {:.3f} m track", start_clearance,
                    track.length));
  std::vector<float> out;
  if (count == 0) return out;
  const Poly& ref = track.index->has_wall ? track.index->wall : track.index->centre;
  const std::vector<double>& hw = track.index->has_wall ? track.index->wall_hw : track.index->centre_hw;
  const double hwmax = *std::max_element(hw.begin(), hw.end());
  const double minx = *std::min_element(ref.x.begin(), ref.x.end()) - hwmax;
  const double maxx = *std::max_element(ref.x.begin(), ref.x.end()) + hwmax;
  const double miny = *std::min_element(ref.y.begin(), ref.y.end()) - hwmax;
  const double maxy = *std::max_element(ref.y.begin(), ref.y.end()) + hwmax;
  const unsigned int max_tries = static_cast<unsigned int>(std::max(20000, 2000 * count));
  for (unsigned int k = 0; k < max_tries && static_cast<int>(out.size() / 3) < count; ++k) {
    RngStream rng(seed, kRngScenario, 0u, k, 0u, 0u);
    const double x = minx + rng.uniform() * (maxx - minx);
    const double y = miny + rng.uniform() * (maxy - miny);
    double d, e, s;
    track.index->query(x, y, d, e, s);
    if (d < lateral_margin) continue;
    if (std::min(s, track.length - s) < start_clearance) continue;
    bool ok = true;
    for (size_t i = 0; i < out.size(); i += 3)
      if (std::hypot(out[i] - x, out[i + 1] - y) < min_spacing) {
        ok = false;
        break;
      }
    if (!ok) continue;
    out.push_back(static_cast<float>(x));
    out.push_back(static_cast<float>(y));
    out.push_back(radius);
  }
  if (static_cast<int>(out.size() / 3) < count)
    bad(fmt::format("placed only {} of {} obstacles in {} random tries on track '{}': lower the "
                    "count, min_spacing_m ({}), start_clearance_m ({}) or lateral_margin_m ({})",
                    out.size() / 3, count, max_tries, track.name, min_spacing, start_clearance,
                    lateral_margin));
  return out;
}


}  // namespace ramppi
