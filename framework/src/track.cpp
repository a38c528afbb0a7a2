// Track geometry: tile and centreline tracks, exact nearest-segment queries, the (e, s, h)
// grid, the smoothed racing line, and random obstacles. See track.hpp and docs/tracks.md.
#include "ramppi/track.hpp"

#include <fmt/format.h>

#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "ramppi/sdk/philox.hpp"
#include "toml_reader.hpp"

namespace ramppi {

namespace detail {

// A closed polyline with segment buckets for nearest-point queries.
struct Poly {
  std::vector<double> x, y;    // n points
  std::vector<double> cum;     // n + 1 cumulative lengths (cum[n] = length)
  std::vector<double> tx, ty;  // unit tangent at each vertex (mean of the two segments)
  double length = 0;
  double bx0 = 0, by0 = 0, bc = 0.05;
  int bnx = 1, bny = 1;
  std::vector<int> bstart, bitems;  // CSR: bucket -> segments

  int n() const { return static_cast<int>(x.size()); }

  void build(const std::vector<float>& xy, double bucket) {
    const int m = static_cast<int>(xy.size() / 2);
    x.resize(m);
    y.resize(m);
    for (int i = 0; i < m; ++i) {
      x[i] = xy[2 * i];
      y[i] = xy[2 * i + 1];
    }
    cum.assign(m + 1, 0.0);
    for (int i = 0; i < m; ++i) {
      const int j = (i + 1) % m;
      cum[i + 1] = cum[i] + std::hypot(x[j] - x[i], y[j] - y[i]);
    }
    length = cum[m];
    tx.resize(m);
    ty.resize(m);
    for (int i = 0; i < m; ++i) {
      const int a = (i + m - 1) % m, b = (i + 1) % m;
      const double l0 = std::hypot(x[i] - x[a], y[i] - y[a]);
      const double l1 = std::hypot(x[b] - x[i], y[b] - y[i]);
      double ux = (x[i] - x[a]) / l0 + (x[b] - x[i]) / l1;
      double uy = (y[i] - y[a]) / l0 + (y[b] - y[i]) / l1;
      double ul = std::hypot(ux, uy);
      if (ul < 1e-12) {  // a cusp: fall back to the outgoing segment
        ux = x[b] - x[i];
        uy = y[b] - y[i];
        ul = std::hypot(ux, uy);
      }
      tx[i] = ux / ul;
      ty[i] = uy / ul;
    }
    double minx = *std::min_element(x.begin(), x.end()), maxx = *std::max_element(x.begin(), x.end());
    double miny = *std::min_element(y.begin(), y.end()), maxy = *std::max_element(y.begin(), y.end());
    bc = bucket;
    bx0 = minx - bc;
    by0 = miny - bc;
    bnx = static_cast<int>(std::ceil((maxx - minx) / bc)) + 2;
    bny = static_cast<int>(std::ceil((maxy - miny) / bc)) + 2;
    std::vector<int> count(static_cast<size_t>(bnx) * bny + 1, 0);
    auto range = [&](int s, int& i0, int& i1, int& j0, int& j1) {
      const int t = (s + 1) % m;
      i0 = bucket_i(std::min(x[s], x[t]));
      i1 = bucket_i(std::max(x[s], x[t]));
      j0 = bucket_j(std::min(y[s], y[t]));
      j1 = bucket_j(std::max(y[s], y[t]));
    };
    for (int s = 0; s < m; ++s) {
      int i0, i1, j0, j1;
      range(s, i0, i1, j0, j1);
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) ++count[j * bnx + i + 1];
    }
    for (size_t k = 1; k < count.size(); ++k) count[k] += count[k - 1];
    bstart = count;
    bitems.assign(count.back(), 0);
    std::vector<int> fill(bstart.begin(), bstart.end() - 1);
    for (int s = 0; s < m; ++s) {
      int i0, i1, j0, j1;
      range(s, i0, i1, j0, j1);
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) bitems[fill[j * bnx + i]++] = s;
    }
  }

  int bucket_i(double v) const {
    return std::clamp(static_cast<int>(std::floor((v - bx0) / bc)), 0, bnx - 1);
  }
  int bucket_j(double v) const {
    return std::clamp(static_cast<int>(std::floor((v - by0) / bc)), 0, bny - 1);
  }

  struct Hit {
    int seg = -1;
    double t = 0, d2 = std::numeric_limits<double>::infinity(), px = 0, py = 0;
  };

  void test_segment(int s, double qx, double qy, Hit& best) const {
    const int t = (s + 1) % n();
    const double ax = x[s], ay = y[s], dx = x[t] - ax, dy = y[t] - ay;
    const double l2 = dx * dx + dy * dy;
    double u = l2 > 0 ? ((qx - ax) * dx + (qy - ay) * dy) / l2 : 0.0;
    u = std::clamp(u, 0.0, 1.0);
    const double px = ax + u * dx, py = ay + u * dy;
    const double d2 = (qx - px) * (qx - px) + (qy - py) * (qy - py);
    if (d2 < best.d2) best = Hit{s, u, d2, px, py};
  }

  // Nearest point over the segments that pass `keep` (ring search over the buckets).
  template <class Keep>
  Hit nearest(double qx, double qy, Keep&& keep) const {
    Hit best;
    const int ci = bucket_i(qx), cj = bucket_j(qy);
    const int rmax = std::max(bnx, bny);
    for (int r = 0; r <= rmax; ++r) {
      for (int j = cj - r; j <= cj + r; ++j) {
        if (j < 0 || j >= bny) continue;
        const bool edge = (j == cj - r || j == cj + r);
        for (int i = ci - r; i <= ci + r; i += (edge || r == 0) ? 1 : 2 * r) {
          if (i < 0 || i >= bnx) continue;
          const int b = j * bnx + i;
          for (int k = bstart[b]; k < bstart[b + 1]; ++k) {
            const int s = bitems[k];
            if (keep(s)) test_segment(s, qx, qy, best);
          }
        }
      }
      // Buckets not yet visited are at least r buckets away.
      if (best.seg >= 0 && std::sqrt(best.d2) <= r * bc) break;
    }
    return best;
  }
  Hit nearest(double qx, double qy) const {
    return nearest(qx, qy, [](int) { return true; });
  }

  double s_of(const Hit& h) const {
    double s = cum[h.seg] + h.t * (cum[h.seg + 1] - cum[h.seg]);
    if (s >= length) s -= length;
    if (s < 0) s += length;
    return s;
  }

  // Progress of the smooth curve through the points: the foot p(t) on a segment where
  // q - p(t) is normal to the tangent interpolated linearly between the segment's vertex
  // tangents. Unlike the nearest point of the polyline, whose foot jumps between the segments
  // on the concave side of a bend (by e times the angle between segments, mm at 1 cm points),
  // this moves continuously with q; it is the nearest point of the curve the polyline samples.
  double smooth_s(const Hit& h, double qx, double qy) const {
    int seg = h.seg;
    const int m = n();
    for (int iter = 0; iter < 8; ++iter) {
      const int b = (seg + 1) % m;
      const double wx = qx - x[seg], wy = qy - y[seg], vx = x[b] - x[seg], vy = y[b] - y[seg];
      const double Dx = tx[b] - tx[seg], Dy = ty[b] - ty[seg];
      // f(t) = (w - t v) . (T_a + t D) = c0 + c1 t + c2 t^2
      const double c0 = wx * tx[seg] + wy * ty[seg];
      const double c1 = wx * Dx + wy * Dy - (vx * tx[seg] + vy * ty[seg]);
      const double c2 = -(vx * Dx + vy * Dy);
      const double f0 = c0, f1 = c0 + c1 + c2;
      if (f0 < 0) {
        seg = (seg + m - 1) % m;
        continue;
      }
      if (f1 > 0) {
        seg = b;
        continue;
      }
      double t;
      if (std::abs(c2) < 1e-12 * std::max(1.0, std::abs(c1))) {
        t = c1 != 0 ? -c0 / c1 : 0.0;
      } else {
        const double disc = std::max(0.0, c1 * c1 - 4 * c2 * c0);
        const double sq = std::sqrt(disc);
        const double q = -0.5 * (c1 + (c1 >= 0 ? sq : -sq));
        const double r1 = q / c2, r2 = q != 0 ? c0 / q : r1;
        t = (r1 >= -1e-9 && r1 <= 1 + 1e-9) ? r1 : r2;
      }
      t = std::clamp(t, 0.0, 1.0);
      double s = cum[seg] + t * (cum[seg + 1] - cum[seg]);
      if (s >= length) s -= length;
      if (s < 0) s += length;
      return s;
    }
    return s_of(h);
  }

  // Signed distance, positive left of the driving direction.
  double signed_dist(const Hit& h, double qx, double qy) const {
    const double d = std::sqrt(h.d2);
    if (d == 0) return 0;
    double ux, uy;
    if (h.t <= 0.0 || h.t >= 1.0) {
      const int v = h.t <= 0.0 ? h.seg : (h.seg + 1) % n();
      ux = tx[v];
      uy = ty[v];
    } else {
      const int t = (h.seg + 1) % n();
      ux = x[t] - x[h.seg];
      uy = y[t] - y[h.seg];
    }
    const double c = ux * (qy - h.py) - uy * (qx - h.px);
    return c >= 0 ? d : -d;
  }

  double lerp(const std::vector<double>& v, const Hit& h) const {
    return v[h.seg] + h.t * (v[(h.seg + 1) % n()] - v[h.seg]);
  }
};

struct TrackIndex {
  Poly centre;
  Poly wall;
  bool has_wall = false;
  std::vector<double> centre_hw;  // per centre vertex (no separate wall)
  std::vector<double> wall_hw;    // per wall vertex
  std::vector<double> centre_sw;  // per centre vertex: progress of its nearest wall-reference point
  double window = 0;              // centre segments considered: |sw - sw(query)| <= window

  static double wrap_abs(double a, double L) {
    a = std::fmod(a, L);
    if (a < 0) a += L;
    return std::min(a, L - a);
  }

  // d, e, s in double.
  void query(double qx, double qy, double& d, double& e, double& s) const {
    if (!has_wall) {
      const Poly::Hit h = centre.nearest(qx, qy);
      e = centre.signed_dist(h, qx, qy);
      s = centre.smooth_s(h, qx, qy);
      d = centre.lerp(centre_hw, h) - std::abs(e);
      return;
    }
    const Poly::Hit w = wall.nearest(qx, qy);
    d = wall.lerp(wall_hw, w) - std::sqrt(w.d2);
    const double sw = wall.s_of(w);
    const double L = wall.length;
    Poly::Hit h = centre.nearest(qx, qy, [&](int seg) {
      return wrap_abs(centre_sw[seg] - sw, L) <= window;
    });
    if (h.seg < 0) h = centre.nearest(qx, qy);
    e = centre.signed_dist(h, qx, qy);
    s = centre.smooth_s(h, qx, qy);
  }

  double wall_distance(double qx, double qy) const {
    if (!has_wall) {
      const Poly::Hit h = centre.nearest(qx, qy);
      return centre.lerp(centre_hw, h) - std::sqrt(h.d2);
    }
    const Poly::Hit w = wall.nearest(qx, qy);
    return wall.lerp(wall_hw, w) - std::sqrt(w.d2);
  }
};

}  // namespace detail

namespace {

using detail::Poly;
using detail::TrackIndex;

constexpr double kPiD = 3.14159265358979323846;
constexpr double kBucket = 0.05;  // m

[[noreturn]] void bad(const std::string& msg) { throw ConfigError(msg); }

// Drops repeated consecutive points and a repeated end point; checks finiteness.
void clean_polyline(std::vector<float>& xy, std::vector<float>* per_point, const char* what) {
  if (xy.size() % 2 != 0) bad(fmt::format("{}: the point list has an odd number of values", what));
  for (float v : xy)
    if (!std::isfinite(v)) bad(fmt::format("{}: every coordinate must be finite", what));
  std::vector<float> out, pp;
  const int m = static_cast<int>(xy.size() / 2);
  for (int i = 0; i < m; ++i) {
    const float px = xy[2 * i], py = xy[2 * i + 1];
    if (!out.empty()) {
      const float qx = out[out.size() - 2], qy = out.back();
      if (std::hypot(px - qx, py - qy) < 1e-7f) continue;
    }
    out.push_back(px);
    out.push_back(py);
    if (per_point) pp.push_back((*per_point)[i]);
  }
  while (out.size() >= 4 &&
         std::hypot(out[0] - out[out.size() - 2], out[1] - out.back()) < 1e-7f) {
    out.resize(out.size() - 2);
    if (per_point) pp.pop_back();
  }
  if (out.size() < 6) bad(fmt::format("{}: a closed centreline needs at least 3 distinct points", what));
  xy = std::move(out);
  if (per_point) *per_point = std::move(pp);
}

// Uniform resampling of a closed polyline: n points, the first at arclength `start`.
std::vector<double> resample_closed(const std::vector<double>& xy, double start, int n) {
  const int m = static_cast<int>(xy.size() / 2);
  std::vector<double> cum(m + 1, 0.0);
  for (int i = 0; i < m; ++i) {
    const int j = (i + 1) % m;
    cum[i + 1] = cum[i] + std::hypot(xy[2 * j] - xy[2 * i], xy[2 * j + 1] - xy[2 * i + 1]);
  }
  const double L = cum[m];
  std::vector<double> out(2 * n);
  int seg = 0;
  start = std::fmod(start, L);
  if (start < 0) start += L;
  // Walk once around from `start`.
  while (seg < m - 1 && cum[seg + 1] <= start) ++seg;
  for (int k = 0; k < n; ++k) {
    double s = start + L * k / n;
    if (s >= L) s -= L;
    if (s < cum[seg]) seg = 0;
    while (seg < m - 1 && cum[seg + 1] <= s) ++seg;
    const double len = cum[seg + 1] - cum[seg];
    const double u = len > 0 ? (s - cum[seg]) / len : 0.0;
    const int j = (seg + 1) % m;
    out[2 * k] = xy[2 * seg] + u * (xy[2 * j] - xy[2 * seg]);
    out[2 * k + 1] = xy[2 * seg + 1] + u * (xy[2 * j + 1] - xy[2 * seg + 1]);
  }
  return out;
}

// Periodic Gaussian smoothing of a closed point list (std in points).
std::vector<double> gauss_smooth(const std::vector<double>& xy, double sigma_pts) {
  const int n = static_cast<int>(xy.size() / 2);
  if (sigma_pts < 0.3) return xy;
  const int rad = std::min(n / 2, static_cast<int>(std::ceil(3.0 * sigma_pts)));
  std::vector<double> w(2 * rad + 1);
  double sum = 0;
  for (int k = -rad; k <= rad; ++k) sum += (w[k + rad] = std::exp(-0.5 * k * k / (sigma_pts * sigma_pts)));
  for (auto& v : w) v /= sum;
  std::vector<double> out(xy.size(), 0.0);
  for (int i = 0; i < n; ++i) {
    double sx = 0, sy = 0;
    for (int k = -rad; k <= rad; ++k) {
      const int j = ((i + k) % n + n) % n;
      sx += w[k + rad] * xy[2 * j];
      sy += w[k + rad] * xy[2 * j + 1];
    }
    out[2 * i] = sx;
    out[2 * i + 1] = sy;
  }
  return out;
}

// Builds the index, progress, side widths and the grid of a track whose xy, half_width and
// (optionally) wall_xy / wall_half_width are set.
void finish_track(Track& t, float cell, float margin, double window) {
  if (!(cell > 0)) bad(fmt::format("track '{}': the grid cell must be > 0 m", t.name));
  auto idx = std::make_shared<TrackIndex>();
  idx->centre.build(t.xy, kBucket);
  idx->has_wall = !t.wall_xy.empty();
  const int n = t.size();
  if (idx->has_wall) {
    idx->wall.build(t.wall_xy, kBucket);
    idx->wall_hw.assign(t.wall_half_width.begin(), t.wall_half_width.end());
    idx->centre_sw.resize(n);
    for (int i = 0; i < n; ++i) {
      const Poly::Hit h = idx->wall.nearest(idx->centre.x[i], idx->centre.y[i]);
      idx->centre_sw[i] = idx->wall.s_of(h);
    }
    idx->window = window;
    t.wall_length = static_cast<float>(idx->wall.length);
  } else {
    idx->centre_hw.assign(t.half_width.begin(), t.half_width.end());
    t.wall_length = static_cast<float>(idx->centre.length);
  }
  t.length = static_cast<float>(idx->centre.length);
  t.s.resize(n);
  for (int i = 0; i < n; ++i) t.s[i] = static_cast<float>(idx->centre.cum[i]);

  // Side widths: along the vertex normal to the first point outside the walls.
  t.left_width.resize(n);
  t.right_width.resize(n);
  if (!idx->has_wall) {
    t.left_width = t.half_width;
    t.right_width = t.half_width;
  } else {
    for (int i = 0; i < n; ++i) {
      const double px = idx->centre.x[i], py = idx->centre.y[i];
      const double nxl = -idx->centre.ty[i], nyl = idx->centre.tx[i];
      for (int side = 0; side < 2; ++side) {
        const double sg = side == 0 ? 1.0 : -1.0;
        auto dist = [&](double a) { return idx->wall_distance(px + sg * a * nxl, py + sg * a * nyl); };
        double lo = 0, hi = 0;
        const double step = 0.01, maxa = 4.0;
        if (dist(0) <= 0) {
          hi = 0;
        } else {
          hi = step;
          while (hi < maxa && dist(hi) > 0) {
            lo = hi;
            hi += step;
          }
          for (int it = 0; it < 40; ++it) {
            const double mid = 0.5 * (lo + hi);
            (dist(mid) > 0 ? lo : hi) = mid;
          }
        }
        (side == 0 ? t.left_width : t.right_width)[i] = static_cast<float>(0.5 * (lo + hi));
      }
    }
    t.half_width.resize(n);
    for (int i = 0; i < n; ++i) t.half_width[i] = std::min(t.left_width[i], t.right_width[i]);
  }

  // Grid: the walls' bounding box plus the margin.
  const Poly& ref = idx->has_wall ? idx->wall : idx->centre;
  const std::vector<double>& refhw = idx->has_wall ? idx->wall_hw : idx->centre_hw;
  const double hwmax = *std::max_element(refhw.begin(), refhw.end());
  const double minx = *std::min_element(ref.x.begin(), ref.x.end()) - hwmax - margin;
  const double maxx = *std::max_element(ref.x.begin(), ref.x.end()) + hwmax + margin;
  const double miny = *std::min_element(ref.y.begin(), ref.y.end()) - hwmax - margin;
  const double maxy = *std::max_element(ref.y.begin(), ref.y.end()) + hwmax + margin;
  t.cell = cell;
  t.nx = static_cast<int>(std::ceil((maxx - minx) / cell));
  t.ny = static_cast<int>(std::ceil((maxy - miny) / cell));
  if (static_cast<double>(t.nx) * t.ny > 4.0e7)
    bad(fmt::format("track '{}': the grid would have {} x {} cells; use a larger cell_m", t.name,
                    t.nx, t.ny));
  t.x0 = static_cast<float>(minx);
  t.y0 = static_cast<float>(miny);
  t.grid.assign(static_cast<size_t>(t.nx) * t.ny * 3, 0.f);
  for (int j = 0; j < t.ny; ++j) {
    const double yc = t.y0 + (j + 0.5) * static_cast<double>(cell);
    for (int i = 0; i < t.nx; ++i) {
      const double xc = t.x0 + (i + 0.5) * static_cast<double>(cell);
      double d, e, s;
      idx->query(xc, yc, d, e, s);
      float* g = &t.grid[3 * (static_cast<size_t>(j) * t.nx + i)];
      g[0] = static_cast<float>(e);
      g[1] = static_cast<float>(s);
      if (g[1] >= t.length) g[1] = 0.f;
      g[2] = static_cast<float>(d + std::abs(e));
    }
  }
  t.index = std::move(idx);
}

// ----- tiles -----

struct Dir {
  int dx, dy;
};
Dir dir_of(char c) {
  switch (c) {
    case 'u': return {0, 1};
    case 'd': return {0, -1};
    case 'l': return {-1, 0};
    default: return {1, 0};
  }
}

struct TileStep {
  int i, j;
  Dir din, dout;
};

// The tiles of a move string in driving order (forward), checked.
std::vector<TileStep> tile_steps(std::string_view moves) {
  const int n = static_cast<int>(moves.size());
  for (int k = 0; k < n; ++k)
    if (std::string_view("udlr").find(moves[k]) == std::string_view::npos)
      bad(fmt::format("move {} is '{}': use only u, d, l, r (next tile up, down, left, right)",
                      k + 1, moves[k]));
  if (n < 4) bad("a closed tile track needs at least 4 moves (e.g. \"urdl\")");
  std::vector<std::pair<int, int>> cells(n + 1);
  cells[0] = {0, 0};
  for (int k = 0; k < n; ++k) {
    const Dir d = dir_of(moves[k]);
    cells[k + 1] = {cells[k].first + d.dx, cells[k].second + d.dy};
  }
  if (cells[n] != cells[0])
    bad(fmt::format("the moves do not close: they end at tile ({}, {}), not back at the first "
                    "tile (0, 0); add or change moves so the counts of u and d, and of l and r, "
                    "match",
                    cells[n].first, cells[n].second));
  std::set<std::pair<int, int>> seen;
  for (int k = 0; k < n; ++k)
    if (!seen.insert(cells[k]).second)
      bad(fmt::format("move {} enters tile ({}, {}) a second time: a tile track may not cross "
                      "itself",
                      k, cells[k].first, cells[k].second));
  std::vector<TileStep> out(n);
  for (int k = 0; k < n; ++k) {
    const Dir din = dir_of(moves[(k + n - 1) % n]), dout = dir_of(moves[k]);
    if (din.dx == -dout.dx && din.dy == -dout.dy)
      bad(fmt::format("move {} reverses the move before it: a tile cannot be left the way it was "
                      "entered",
                      k + 1));
    out[k] = TileStep{cells[k].first, cells[k].second, din, dout};
  }
  return out;
}

// The tile centreline from the entry edge of steps[0], points every <= spacing.
std::vector<double> tile_centreline(const std::vector<TileStep>& steps, const TileTrackOptions& o) {
  const double T = o.tile_m, R = o.corner_radius_m;
  std::vector<double> xy;
  for (const TileStep& st : steps) {
    const double cx = o.origin_x + (st.i + 0.5) * T, cy = o.origin_y + (st.j + 0.5) * T;
    const double ix = st.din.dx, iy = st.din.dy, ox = st.dout.dx, oy = st.dout.dy;
    const double mx = cx - ix * T / 2, my = cy - iy * T / 2;  // entry edge midpoint
    const bool straight = (st.din.dx == st.dout.dx && st.din.dy == st.dout.dy);
    const double L1 = T / 2 - R, La = kPiD / 2 * R;
    const double total = straight ? T : 2 * L1 + La;
    const int steps_n = std::max(1, static_cast<int>(std::ceil(total / o.spacing_m - 1e-9)));
    for (int k = 0; k < steps_n; ++k) {
      const double u = total * k / steps_n;
      double px, py;
      if (straight) {
        px = mx + ix * u;
        py = my + iy * u;
      } else if (u < L1) {
        px = mx + ix * u;
        py = my + iy * u;
      } else if (u < L1 + La) {
        const double th = (u - L1) / R;
        const double qx = mx + ix * L1 + ox * R, qy = my + iy * L1 + oy * R;  // arc centre
        px = qx + R * (-ox * std::cos(th) + ix * std::sin(th));
        py = qy + R * (-oy * std::cos(th) + iy * std::sin(th));
      } else {
        px = cx + ox * (R + (u - L1 - La));
        py = cy + oy * (R + (u - L1 - La));
      }
      xy.push_back(px);
      xy.push_back(py);
    }
  }
  return xy;
}

std::vector<float> to_float(const std::vector<double>& v) { return std::vector<float>(v.begin(), v.end()); }

// Rotates a closed polyline so that it starts at its point nearest to (sx, sy).
std::vector<double> start_at(const std::vector<double>& xy, double sx, double sy, double spacing) {
  Poly p;
  p.build(to_float(xy), kBucket);
  const Poly::Hit h = p.nearest(sx, sy);
  const double s0 = p.s_of(h);
  const int n = std::max(3, static_cast<int>(std::lround(p.length / spacing)));
  return resample_closed(xy, s0, n);
}

// The smoothed racing line inside the band of half-width hw around the tile centreline.
// Each point of the line stays on the cross-section (normal line) of its own tile-centreline
// point: P_i = C_i + o_i N_i with |o_i| <= hw - margin, so the line can never jump a wall into
// another part of the track. A pass smooths the line with a periodic Gaussian (std
// smoothing_m along the line) and moves each point back onto its cross-section, clamped.
// Point 0 sits on the cross-section at tile progress 0: the start line.
std::vector<double> racing_line(const std::vector<double>& tile_xy, double hw,
                                const TileTrackOptions& o) {
  const RacingLineOptions& r = o.racing_line;
  Poly c;
  c.build(to_float(tile_xy), kBucket);
  const int n = c.n();
  const double ds = c.length / n;
  const double lim = hw - r.margin_m;
  std::vector<double> off(n, 0.0), P(tile_xy);
  for (int pass = 0; pass < r.passes; ++pass) {
    const std::vector<double> Q = gauss_smooth(P, r.smoothing_m / ds);
    for (int i = 0; i < n; ++i) {
      const double nxl = -c.ty[i], nyl = c.tx[i];
      off[i] = std::clamp((Q[2 * i] - c.x[i]) * nxl + (Q[2 * i + 1] - c.y[i]) * nyl, -lim, lim);
      P[2 * i] = c.x[i] + off[i] * nxl;
      P[2 * i + 1] = c.y[i] + off[i] * nyl;
    }
  }
  double len = 0;
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    len += std::hypot(P[2 * j] - P[2 * i], P[2 * j + 1] - P[2 * i + 1]);
  }
  const int m = std::max(3, static_cast<int>(std::lround(len / o.spacing_m)));
  return resample_closed(P, 0.0, m);
}

// Index of the cell pair in a list of steps, or -1.
int find_step(const std::vector<TileStep>& steps, int i, int j) {
  for (size_t k = 0; k < steps.size(); ++k)
    if (steps[k].i == i && steps[k].j == j) return static_cast<int>(k);
  return -1;
}

// Periodic cubic spline in chord length through xy; also returns, per output point, the
// input segment and the fraction along it.
std::vector<double> spline_closed(const std::vector<double>& xy, double spacing,
                                  std::vector<std::pair<int, double>>* where) {
  const int n = static_cast<int>(xy.size() / 2);
  std::vector<double> h(n);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    h[i] = std::hypot(xy[2 * j] - xy[2 * i], xy[2 * j + 1] - xy[2 * i + 1]);
  }
  Eigen::SparseMatrix<double> A(n, n);
  std::vector<Eigen::Triplet<double>> trip;
  for (int i = 0; i < n; ++i) {
    const int a = (i + n - 1) % n, b = (i + 1) % n;
    trip.emplace_back(i, a, h[a]);
    trip.emplace_back(i, i, 2 * (h[a] + h[i]));
    trip.emplace_back(i, b, h[i]);
  }
  A.setFromTriplets(trip.begin(), trip.end());  // duplicates (n = 3... ) are summed
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(A);
  if (lu.info() != Eigen::Success) bad("the centreline spline cannot be built: check the points");
  std::vector<double> out;
  Eigen::VectorXd M[2];
  for (int c = 0; c < 2; ++c) {
    Eigen::VectorXd rhs(n);
    for (int i = 0; i < n; ++i) {
      const int a = (i + n - 1) % n, b = (i + 1) % n;
      rhs[i] = 6 * ((xy[2 * b + c] - xy[2 * i + c]) / h[i] - (xy[2 * i + c] - xy[2 * a + c]) / h[a]);
    }
    M[c] = lu.solve(rhs);
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    const int k_n = std::max(1, static_cast<int>(std::ceil(h[i] / spacing - 1e-9)));
    for (int k = 0; k < k_n; ++k) {
      const double tau = h[i] * k / k_n;
      const double hh = h[i];
      for (int c = 0; c < 2; ++c) {
        const double yi = xy[2 * i + c], yj = xy[2 * j + c];
        const double Mi = M[c][i], Mj = M[c][j];
        out.push_back(Mi * std::pow(hh - tau, 3) / (6 * hh) + Mj * std::pow(tau, 3) / (6 * hh) +
                      (yi / hh - Mi * hh / 6) * (hh - tau) + (yj / hh - Mj * hh / 6) * tau);
      }
      if (where) where->emplace_back(i, static_cast<double>(k) / k_n);
    }
  }
  return out;
}

}  // namespace

// ----- Track members -----

TrackView Track::view() const {
  TrackView v{};
  v.grid = grid.empty() ? nullptr : grid.data();
  v.nx = nx;
  v.ny = ny;
  v.x0 = x0;
  v.y0 = y0;
  v.cell = cell;
  v.length = length;
  return v;
}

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

double tile_centreline_length(std::string_view moves, float tile_m, float corner_radius_m) {
  const auto steps = tile_steps(moves);
  int straights = 0, turns = 0;
  for (const auto& s : steps) (s.din.dx == s.dout.dx && s.din.dy == s.dout.dy ? straights : turns)++;
  const double T = tile_m, R = corner_radius_m;
  return straights * T + turns * (2 * (T / 2 - R) + kPiD / 2 * R);
}

Track make_tile_track(std::string_view moves, const TileTrackOptions& o) {
  if (!(o.tile_m > 0)) bad("tile_m must be > 0");
  if (!(o.corner_radius_m > 0 && o.corner_radius_m <= o.tile_m / 2 + 1e-6f))
    bad(fmt::format("corner_radius_m = {} must be in (0, tile_m / 2 = {}]", o.corner_radius_m,
                    o.tile_m / 2));
  if (!(o.wall_m >= 0 && o.wall_m < o.tile_m / 2))
    bad(fmt::format("wall_m = {} must be in [0, tile_m / 2 = {})", o.wall_m, o.tile_m / 2));
  if (!(o.spacing_m > 0 && o.spacing_m <= o.tile_m / 4))
    bad(fmt::format("spacing_m = {} must be in (0, tile_m / 4]", o.spacing_m));
  auto steps = tile_steps(moves);
  const int n = static_cast<int>(steps.size());
  if (o.reverse) {
    std::vector<TileStep> r(n);
    for (int k = 0; k < n; ++k) {
      const TileStep& f = steps[(n - k) % n];
      r[k] = TileStep{f.i, f.j, Dir{-f.dout.dx, -f.dout.dy}, Dir{-f.din.dx, -f.din.dy}};
    }
    steps = std::move(r);
  }
  if (!o.has_start_xy) {
    const int k0 = find_step(steps, o.start_tile_i, o.start_tile_j);
    if (k0 < 0)
      bad(fmt::format("start tile ({}, {}) is not one of the track's tiles", o.start_tile_i,
                      o.start_tile_j));
    std::rotate(steps.begin(), steps.begin() + k0, steps.end());
  }
  std::vector<double> tile_xy = tile_centreline(steps, o);
  if (o.has_start_xy) tile_xy = start_at(tile_xy, o.start_x, o.start_y, o.spacing_m);
  const double hw = o.tile_m / 2 - o.wall_m;
  Track t;
  t.name = o.name;
  if (!o.racing_line.enabled) {
    t.xy = to_float(tile_xy);
    t.half_width.assign(t.xy.size() / 2, static_cast<float>(hw));
    finish_track(t, o.cell_m, o.grid_margin_m, 0.0);
    return t;
  }
  const RacingLineOptions& r = o.racing_line;
  if (!(r.margin_m >= 0 && r.margin_m < hw))
    bad(fmt::format("racing_line.margin_m = {} must be in [0, half-width {})", r.margin_m, hw));
  if (!(r.smoothing_m >= 0) || r.passes < 0 || r.passes > 1000)
    bad("racing_line: smoothing_m must be >= 0 and passes in [0, 1000]");
  const double window = o.tile_m;
  t.wall_xy = to_float(tile_xy);
  t.wall_half_width.assign(t.wall_xy.size() / 2, static_cast<float>(hw));
  t.xy = to_float(racing_line(tile_xy, hw, o));
  clean_polyline(t.xy, nullptr, ("track '" + t.name + "' racing line").c_str());
  finish_track(t, o.cell_m, o.grid_margin_m, window);
  return t;
}

std::vector<float> closed_spline(const std::vector<float>& xy, float spacing_m) {
  std::vector<float> c = xy;
  clean_polyline(c, nullptr, "spline");
  return to_float(spline_closed(std::vector<double>(c.begin(), c.end()), spacing_m, nullptr));
}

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

// ----- the track file -----

namespace {

const std::vector<std::string> kCommonKeys = {"name", "cell_m", "grid_margin_m", "spacing_m",
                                              "start_xy"};
const std::vector<std::string> kCentreKeys = {"centreline", "half_width_m", "interpolation"};
const std::vector<std::string> kTileKeys = {"tiles",  "tile_m",     "corner_radius_m",
                                            "wall_m", "origin",     "start_tile",
                                            "direction", "racing_line"};

std::pair<double, double> read_pair(detail::TableReader& r, std::string_view key,
                                    std::string_view example) {
  size_t row = 0;
  auto v = r.get_float_list(key, &row);
  if (!v || row != 0 || v->size() != 2 || !std::isfinite((*v)[0]) || !std::isfinite((*v)[1]))
    r.fail(key, fmt::format("write it as two numbers, e.g. {} = {}", key, example));
  return {(*v)[0], (*v)[1]};
}

}  // namespace

Track load_track(const std::filesystem::path& file) {
  const std::string fname = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw ConfigError(fmt::format("{}: cannot open the track file: check the path (relative "
                                  "paths are relative to the config that names the file)",
                                  fname));
  const toml::table root = detail::parse_toml_file(fname);
  detail::TableReader top(root, fname, "");
  const toml::table* tt = top.get_table("track");
  if (!tt)
    top.fail_here("a track file needs a [track] table (docs/tracks.md): [track] with "
                  "centreline = [[x, y], ...] and half_width_m, or tiles = \"...\"");
  top.finish();
  detail::TableReader r(*tt, fname, "track");

  const bool has_c = r.has("centreline"), has_t = r.has("tiles");
  if (has_c && has_t)
    r.fail("tiles", "give either tiles = \"...\" or centreline = [[x, y], ...], not both");
  if (!has_c && !has_t)
    r.fail_here("[track] needs centreline = [[x, y], ...] with half_width_m = ..., or "
                "tiles = \"...\" (the tile form); see docs/tracks.md");
  for (const auto& k : has_c ? kTileKeys : kCentreKeys)
    if (r.has(k))
      r.fail(k, has_c ? "belongs to the tile form (tiles = \"...\"); this track is a centreline "
                        "list: remove it"
                      : "belongs to the centreline form (centreline = [[x, y], ...]); this "
                        "track is made of tiles: remove it");

  const std::string name = r.string_or("name", file.stem().string());
  const double cell = r.float_or("cell_m", 0.01);
  r.require(cell >= 0.001 && cell <= 0.1, "cell_m", "must be in [0.001, 0.1] m");
  const double margin = r.float_or("grid_margin_m", 0.3);
  r.require(margin >= 0 && margin <= 5, "grid_margin_m", "must be in [0, 5] m");
  const double spacing = r.float_or("spacing_m", 0.01);
  r.require(spacing >= 0.001 && spacing <= 0.1, "spacing_m", "must be in [0.001, 0.1] m");
  std::optional<std::pair<double, double>> start_xy;
  if (r.has("start_xy")) start_xy = read_pair(r, "start_xy", "[2.22, 1.8]");

  auto wrap = [&](std::string_view key, auto&& fn) -> Track {
    try {
      return fn();
    } catch (const ConfigError& e) {
      if (key.empty()) r.fail_here(fmt::format("track '{}': {}", name, e.what()));
      r.fail(key, e.what());
    }
  };

  if (has_c) {
    size_t row = 0;
    auto pts = r.get_float_list("centreline", &row);
    if (row != 2 || pts->size() < 6)
      r.fail("centreline", "write the centreline as rows [[x, y], ...] (m), at least 3 points, "
                           "in driving order, closed (the last point joins the first)");
    for (double v : *pts) r.require(std::isfinite(v), "centreline", "every value must be finite");
    std::vector<double> xy(*pts);
    const size_t m_in = xy.size() / 2;
    std::vector<double> hw;
    const toml::node* hn = r.node("half_width_m");
    if (!hn) r.fail_here("the centreline form needs half_width_m = 0.28 (m, one value or one per point)");
    if (hn->is_array()) {
      size_t hr = 0;
      hw = *r.get_float_list("half_width_m", &hr);
      if (hr != 0) r.fail("half_width_m", "write one number per centreline point, e.g. [0.28, 0.3, ...]");
      if (hw.size() != m_in)
        r.fail("half_width_m", fmt::format("has {} values for {} centreline points: give one per "
                                           "point or a single number",
                                           hw.size(), m_in));
    } else {
      hw.assign(m_in, r.get_float("half_width_m").value());
    }
    for (double h : hw) r.require(std::isfinite(h) && h > 0 && h < 10, "half_width_m", "every half-width must be in (0, 10) m");
    // A repeated end point is allowed in the file (dropped).
    if (m_in >= 4 && std::hypot(xy[0] - xy[2 * m_in - 2], xy[1] - xy[2 * m_in - 1]) < 1e-9) {
      xy.resize(2 * m_in - 2);
      hw.pop_back();
    }
    const std::string interp = r.string_or("interpolation", "spline");
    if (interp != "spline" && interp != "linear")
      r.fail("interpolation", "must be \"spline\" (periodic cubic through the points) or \"linear\"");
    r.finish();
    return wrap("centreline", [&] {
      std::vector<float> fxy(xy.begin(), xy.end()), fhw(hw.begin(), hw.end());
      clean_polyline(fxy, &fhw, "centreline");
      std::vector<double> dxy(fxy.begin(), fxy.end());
      std::vector<double> dense;
      std::vector<float> dhw;
      const int m = static_cast<int>(fhw.size());
      if (interp == "spline") {
        std::vector<std::pair<int, double>> where;
        dense = spline_closed(dxy, spacing, &where);
        for (auto [i, u] : where) dhw.push_back(static_cast<float>(fhw[i] + u * (fhw[(i + 1) % m] - fhw[i])));
      } else {
        for (int i = 0; i < m; ++i) {
          const int j = (i + 1) % m;
          const double len = std::hypot(dxy[2 * j] - dxy[2 * i], dxy[2 * j + 1] - dxy[2 * i + 1]);
          const int k_n = std::max(1, static_cast<int>(std::ceil(len / spacing - 1e-9)));
          for (int k = 0; k < k_n; ++k) {
            const double u = static_cast<double>(k) / k_n;
            dense.push_back(dxy[2 * i] + u * (dxy[2 * j] - dxy[2 * i]));
            dense.push_back(dxy[2 * i + 1] + u * (dxy[2 * j + 1] - dxy[2 * i + 1]));
            dhw.push_back(static_cast<float>(fhw[i] + u * (fhw[j] - fhw[i])));
          }
        }
      }
      if (start_xy) {
        // rotate both lists to the point nearest start_xy (nearest vertex; dense enough)
        const int nd = static_cast<int>(dhw.size());
        int best = 0;
        double bd = std::numeric_limits<double>::infinity();
        for (int i = 0; i < nd; ++i) {
          const double dd = std::hypot(dense[2 * i] - start_xy->first, dense[2 * i + 1] - start_xy->second);
          if (dd < bd) {
            bd = dd;
            best = i;
          }
        }
        std::rotate(dense.begin(), dense.begin() + 2 * best, dense.end());
        std::rotate(dhw.begin(), dhw.begin() + best, dhw.end());
      }
      return make_track_from_centreline(to_float(dense), dhw, static_cast<float>(cell), name,
                                        static_cast<float>(margin));
    });
  }

  TileTrackOptions o;
  o.name = name;
  o.cell_m = static_cast<float>(cell);
  o.grid_margin_m = static_cast<float>(margin);
  o.spacing_m = static_cast<float>(spacing);
  const std::string moves = r.get_string("tiles").value();
  std::vector<TileStep> steps;
  try {
    steps = tile_steps(moves);
  } catch (const ConfigError& e) {
    r.fail("tiles", e.what());
  }
  o.tile_m = static_cast<float>(r.float_or("tile_m", 0.6));
  r.require(o.tile_m > 0 && o.tile_m <= 100, "tile_m", "must be in (0, 100] m");
  o.corner_radius_m = static_cast<float>(r.float_or("corner_radius_m", o.tile_m / 2));
  r.require(o.corner_radius_m > 0 && o.corner_radius_m <= o.tile_m / 2 + 1e-6f, "corner_radius_m",
            fmt::format("must be in (0, tile_m / 2 = {}] m", o.tile_m / 2));
  o.wall_m = static_cast<float>(r.float_or("wall_m", 0.087 * o.tile_m));
  r.require(o.wall_m >= 0 && o.wall_m < o.tile_m / 2, "wall_m",
            fmt::format("must be in [0, tile_m / 2 = {}) m", o.tile_m / 2));
  r.require(o.spacing_m <= o.tile_m / 4, "spacing_m", "must be at most tile_m / 4");
  if (r.has("origin")) {
    auto [ox, oy] = read_pair(r, "origin", "[0.0, 0.0]");
    o.origin_x = static_cast<float>(ox);
    o.origin_y = static_cast<float>(oy);
  }
  if (const toml::array* st = r.get_array("start_tile")) {
    if (start_xy) r.fail("start_tile", "give start_tile or start_xy, not both");
    if (st->size() != 2 || !(*st)[0].is_integer() || !(*st)[1].is_integer())
      r.fail("start_tile", "write it as two integers [column, row], the move string's first "
                           "tile being [0, 0]");
    o.start_tile_i = static_cast<int>((*st)[0].as_integer()->get());
    o.start_tile_j = static_cast<int>((*st)[1].as_integer()->get());
    if (find_step(steps, o.start_tile_i, o.start_tile_j) < 0) {
      std::string list;
      for (const auto& s : steps) list += fmt::format("{}[{}, {}]", list.empty() ? "" : " ", s.i, s.j);
      r.fail("start_tile", fmt::format("is not one of the track's tiles: {}", list));
    }
  }
  if (start_xy) {
    o.has_start_xy = true;
    o.start_x = static_cast<float>(start_xy->first);
    o.start_y = static_cast<float>(start_xy->second);
  }
  const std::string dir = r.string_or("direction", "forward");
  if (dir != "forward" && dir != "reverse")
    r.fail("direction", "must be \"forward\" (drive the moves in order) or \"reverse\"");
  o.reverse = dir == "reverse";
  if (const toml::table* rl = r.get_table("racing_line")) {
    detail::TableReader rr(*rl, fname, "track.racing_line");
    o.racing_line.enabled = rr.bool_or("enabled", true);
    o.racing_line.smoothing_m = static_cast<float>(rr.float_or("smoothing_m", 0.33));
    rr.require(o.racing_line.smoothing_m >= 0 && o.racing_line.smoothing_m <= 10, "smoothing_m",
               "must be in [0, 10] m");
    const long long passes = rr.int_or("passes", 1);
    rr.require(passes >= 0 && passes <= 1000, "passes", "must be in [0, 1000]");
    o.racing_line.passes = static_cast<int>(passes);
    o.racing_line.margin_m = static_cast<float>(rr.float_or("margin_m", 0.05));
    const double hw = o.tile_m / 2 - o.wall_m;
    rr.require(o.racing_line.margin_m >= 0 && o.racing_line.margin_m < hw, "margin_m",
               fmt::format("must be in [0, {}) m (the drivable half-width)", hw));
    rr.finish();
  }
  r.finish();
  return wrap("", [&] { return make_tile_track(moves, o); });
}

}  // namespace ramppi
