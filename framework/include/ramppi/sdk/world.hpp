// ramppi SDK: the world the costs see, as plain arrays (host and device alike).
//
// Frames: one planar world frame, metres; the track's progress coordinate s runs along
// its centreline from the start/finish line, in metres.
#pragma once
#include "hd.hpp"

namespace ramppi {

// The track sampled on a regular grid. Cell (i, j) (column i along x, row j along y)
// holds, at its centre (x0 + (i + 0.5) cell, y0 + (j + 0.5) cell), three floats:
//   e  signed lateral offset from the centreline (left of the driving direction positive), m
//   s  progress along the centreline of the nearest centreline point, in [0, length), m
//   h  half-width of the drivable track at that centreline point, m
struct TrackView {
  const float* grid;  // [ny][nx][3], row-major; nullptr when the world has no track
  int nx, ny;
  float x0, y0;  // lower-left corner of the grid, m
  float cell;    // cell size, m
  float length;  // centreline length, m
};

// What the costs need at one position (T = float; the CPU backend's SIMD lanes use LaneF).
template <class T>
struct TrackPointT {
  T d;  // signed distance to the nearest boundary, positive inside the track, m
  T e;  // signed lateral deviation from the centreline, m
  T s;  // progress along the centreline, [0, length), m
};
using TrackPoint = TrackPointT<float>;

// Bilinear interpolation on the grid; the progress seam at s = 0 / length is unwrapped
// before interpolating. Outside the grid the query clamps to its edge and reports
// the point as 1 m outside the track. Written with choose / trunc_to_int / gather_run (hd.hpp) so
// that it also runs on lanes of positions; for T = float it is the plain scalar code.
template <class T>
RAMPPI_HD inline TrackPointT<T> track_query(const TrackView& t, T x, T y) {
  TrackPointT<T> r;
  r.d = -1.f;
  r.e = 1.f;
  r.s = 0.f;
  if (t.grid == nullptr) return r;
  const T gx = (x - t.x0) / t.cell - 0.5f;
  const T gy = (y - t.y0) / t.cell - 0.5f;
  const auto outside = !(gx >= 0.f && gy >= 0.f && gx <= t.nx - 1.f && gy <= t.ny - 1.f);
  const T cx = clampf(gx, 0.f, t.nx - 1.001f);
  const T cy = clampf(gy, 0.f, t.ny - 1.001f);
  const auto i = trunc_to_int(cx);
  const auto j = trunc_to_int(cy);
  const T fx = cx - to_float(i);
  const T fy = cy - to_float(j);
  const auto c00 = 3 * (j * t.nx + i);
  const auto c01 = c00 + 3 * t.nx;
  const T w00 = (1.f - fx) * (1.f - fy), w10 = fx * (1.f - fy);
  const T w01 = (1.f - fx) * fy, w11 = fx * fy;
  // The corners (i, j), (i + 1, j) are 6 consecutive floats (e, s, h of each), as are
  // (i, j + 1), (i + 1, j + 1).
  T r0[6], r1[6];
  gather_run<6>(t.grid, c00, r0);
  gather_run<6>(t.grid, c01, r1);
  const T e = w00 * r0[0] + w10 * r0[3] + w01 * r1[0] + w11 * r1[3];
  const T h = w00 * r0[2] + w10 * r0[5] + w01 * r1[2] + w11 * r1[5];
  // Unwrap progress relative to the first corner so the seam does not smear.
  const T s0 = r0[1];
  const float half = 0.5f * t.length;
  T ds10 = r0[4] - s0, ds01 = r1[1] - s0, ds11 = r1[4] - s0;
  ds10 += choose(ds10 > half, -t.length, choose(ds10 < -half, t.length, 0.f));
  ds01 += choose(ds01 > half, -t.length, choose(ds01 < -half, t.length, 0.f));
  ds11 += choose(ds11 > half, -t.length, choose(ds11 < -half, t.length, 0.f));
  T s = s0 + w10 * ds10 + w01 * ds01 + w11 * ds11;
  s = choose(s < 0.f, s + t.length, s);
  s = choose(s >= t.length, s - t.length, s);
  r.e = e;
  r.s = s;
  r.d = choose(outside, -1.f, h - fabsf(e));
  return r;
}

// Progress from s_from to s_to along a closed centreline, wrapped into [-length/2, length/2).
template <class T>
RAMPPI_HD inline T track_progress(const TrackView& t, T s_from, T s_to) {
  T ds = s_to - s_from;
  const float half = 0.5f * t.length;
  ds = choose(ds >= half, ds - t.length, ds);
  ds = choose(ds < -half, ds + t.length, ds);
  return ds;
}

// Circles: obstacles[3 i + 0..2] = (x, y, radius), m.
struct World {
  TrackView track;
  const float* obstacles;
  int n_obstacles;
};

// What a cost sees besides the state: the world and the state the iteration started from.
struct CostContext {
  World world;
  float x0[kMaxStateDim];  // the measured state x(0) of this iteration
  int state_dim;
  float dt;  // controller step DT, s
};

}  // namespace ramppi
