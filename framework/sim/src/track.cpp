// Track: queries on a built track, and a track from a closed centreline.
#include "ramppi/sim/track.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "track_geometry.hpp"

namespace ramppi {

using namespace detail;

TrackPoint Track::exact(float x, float y) const {
  TrackPoint p{-1.f, 1.f, 0.f};
  if (!index) return p;
  double d, e, s;
  index->query(x, y, d, e, s);
  p.d = static_cast<float>(d);
  p.e = static_cast<float>(e);
  p.s = static_cast<float>(s);
  if (p.s >= length) p.s = 0.f;
  return p;
}

Track::Pose Track::pose_at(float s_query) const {
  if (!index) return Pose{0.f, 0.f, 0.f};
  const Poly& c = index->centre;
  double sq = std::fmod(static_cast<double>(s_query), c.length);
  if (sq < 0) sq += c.length;
  auto it = std::upper_bound(c.cum.begin(), c.cum.end(), sq);
  int seg = std::clamp(static_cast<int>(it - c.cum.begin()) - 1, 0, c.n() - 1);
  const int j = (seg + 1) % c.n();
  const double len = c.cum[seg + 1] - c.cum[seg];
  const double u = len > 0 ? (sq - c.cum[seg]) / len : 0.0;
  Pose p;
  p.x = static_cast<float>(c.x[seg] + u * (c.x[j] - c.x[seg]));
  p.y = static_cast<float>(c.y[seg] + u * (c.y[j] - c.y[seg]));
  // The tangent of the smooth curve the points sample (vertex tangents interpolated).
  p.heading = static_cast<float>(std::atan2(c.ty[seg] + u * (c.ty[j] - c.ty[seg]),
                                            c.tx[seg] + u * (c.tx[j] - c.tx[seg])));
  return p;
}

std::vector<float> Track::boundary(bool left) const {
  if (!index) return {};
  const bool w = index->has_wall;
  const Poly& ref = w ? index->wall : index->centre;
  const std::vector<double>& hw = w ? index->wall_hw : index->centre_hw;
  std::vector<float> out(2 * ref.n());
  const double sg = left ? 1.0 : -1.0;
  for (int i = 0; i < ref.n(); ++i) {
    out[2 * i] = static_cast<float>(ref.x[i] - sg * hw[i] * ref.ty[i]);
    out[2 * i + 1] = static_cast<float>(ref.y[i] + sg * hw[i] * ref.tx[i]);
  }
  return out;
}


// ----- construction -----

Track make_track_from_centreline(std::vector<float> xy, std::vector<float> half_width, float cell,
                                 std::string name, float grid_margin_m) {
  const size_t m = xy.size() / 2;
  if (half_width.size() == 1) half_width.assign(m, half_width[0]);
  if (half_width.size() != m)
    bad(fmt::format("track '{}': {} half-widths for {} centreline points; give one value or one "
                    "per point",
                    name, half_width.size(), m));
  for (float h : half_width)
    if (!(h > 0) || !std::isfinite(h))
      bad(fmt::format("track '{}': every half-width must be a finite number > 0 m", name));
  clean_polyline(xy, &half_width, ("track '" + name + "'").c_str());
  Track t;
  t.name = std::move(name);
  t.xy = std::move(xy);
  t.half_width = std::move(half_width);
  finish_track(t, cell, grid_margin_m, 0.0);
  return t;
}


std::vector<float> closed_spline(const std::vector<float>& xy, float spacing_m) {
  std::vector<float> c = xy;
  clean_polyline(c, nullptr, "spline");
  return to_float(spline_closed(std::vector<double>(c.begin(), c.end()), spacing_m, nullptr));
}

}  // namespace ramppi
