// Random obstacles over the drivable area of a track, from a seed.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "ramppi/sdk/philox.hpp"
#include "ramppi/sim/track.hpp"
#include "track_geometry.hpp"

namespace ramppi {

using namespace detail;

namespace {

// The widest free stretch of cross-section i of the band around `ref` (the normal line of
// point i, from -hw to +hw) left by the obstacles `obs` (x, y, r triples): each disc cuts the
// line in a chord, clipped to the band.
double widest_gap(const Poly& ref, int i, double hw, const std::vector<float>& obs) {
  std::vector<std::pair<double, double>> cut;
  const double cx = ref.x[i], cy = ref.y[i], tx = ref.tx[i], ty = ref.ty[i];
  for (size_t k = 0; k < obs.size(); k += 3) {
    const double dx = obs[k] - cx, dy = obs[k + 1] - cy, r = obs[k + 2];
    const double along = dx * tx + dy * ty;
    if (std::abs(along) >= r) continue;
    const double c = -dx * ty + dy * tx, half = std::sqrt(r * r - along * along);
    const double lo = std::max(-hw, c - half), hi = std::min(hw, c + half);
    if (lo < hi) cut.emplace_back(lo, hi);
  }
  std::sort(cut.begin(), cut.end());
  double pos = -hw, best = 0;
  for (const auto& [lo, hi] : cut) {
    best = std::max(best, lo - pos);
    pos = std::max(pos, hi);
  }
  return std::max(best, hw - pos);
}

}  // namespace

// ----- random obstacles -----

std::vector<float> random_obstacles(const Track& track, int count, float radius,
                                    unsigned long long seed, float min_spacing,
                                    float start_clearance, float lateral_margin, float passage_m) {
  if (count < 0) bad("the obstacle count must be >= 0");
  if (!(passage_m >= 0)) bad("passage_m must be >= 0");
  if (!(radius > 0)) bad("the obstacle radius must be > 0");
  if (!track.index) bad("the track has no geometry");
  if (2 * start_clearance >= track.length)
    bad(fmt::format("start_clearance_m = {} leaves no room on a {:.3f} m track", start_clearance,
                    track.length));
  std::vector<float> out;
  if (count == 0) return out;
  const Poly& ref = track.index->has_wall ? track.index->wall : track.index->centre;
  const std::vector<double>& hw = track.index->has_wall ? track.index->wall_hw
                                                        : track.index->centre_hw;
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
    // The cross-sections this disc reaches must keep a free stretch of passage_m.
    for (int i = 0; passage_m > 0 && i < ref.n(); ++i)
      if (std::hypot(ref.x[i] - out[out.size() - 3], ref.y[i] - out[out.size() - 2]) <
              radius + hw[i] &&
          widest_gap(ref, i, hw[i], out) < passage_m) {
        out.resize(out.size() - 3);
        break;
      }
  }
  if (static_cast<int>(out.size() / 3) < count)
    bad(
        fmt::format("placed only {} of {} obstacles in {} random tries on track '{}': lower the "
                    "count, min_spacing_m ({}), start_clearance_m ({}), lateral_margin_m ({}) "
                    "or passage_m ({})",
                    out.size() / 3, count, max_tries, track.name, min_spacing, start_clearance,
                    lateral_margin, passage_m));
  return out;
}

}  // namespace ramppi
