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
  float x0, y0;       // lower-left corner of the grid, m
  float cell;         // cell size, m
  float length;       // centreline length, m
};

// What the costs need at one position.
struct TrackPoint {
  float d;  // signed distance to the nearest boundary, positive inside the track, m
  float e;  // signed lateral deviation from the centreline, m
  float s;  // progress along the centreline, [0, length), m
};

// Bilinear interpolation on the grid; the progress seam at s = 0 / length is unwrapped
// before interpolating. Outside the grid the query clamps to its edge and reports
// the point as 1 m outside the track.
RAMPPI_HD inline TrackPoint track_query(const TrackView& t, float x, float y) {
  TrackPoint r;
  r.d = -1.f;
  r.e = 1.f;
  r.s = 0.f;
  if (t.grid == nullptr) return r;
  const float gx = (x - t.x0) / t.cell - 0.5f;
  const float gy = (y - t.y0) / t.cell - 0.5f;
  const bool outside = !(gx >= 0.f && gy >= 0.f && gx <= t.nx - 1.f && gy <= t.ny - 1.f);
  const float cx = clampf(gx, 0.f, t.nx - 1.001f);
  const float cy = clampf(gy, 0.f, t.ny - 1.001f);
  const int i = static_cast<int>(cx);
  const int j = static_cast<int>(cy);
  const float fx = cx - i;
  const float fy = cy - j;
  const float* c00 = t.grid + 3 * (j * t.nx + i);
  const float* c10 = c00 + 3;
  const float* c01 = c00 + 3 * t.nx;
  const float* c11 = c01 + 3;
  const float w00 = (1.f - fx) * (1.f - fy), w10 = fx * (1.f - fy);
  const float w01 = (1.f - fx) * fy, w11 = fx * fy;
  const float e = w00 * read_only(c00) + w10 * read_only(c10) + w01 * read_only(c01) +
                  w11 * read_only(c11);
  const float h = w00 * read_only(c00 + 2) + w10 * read_only(c10 + 2) + w01 * read_only(c01 + 2) +
                  w11 * read_only(c11 + 2);
  // Unwrap progress relative to the first corner so the seam does not smear.
  const float s0 = read_only(c00 + 1);
  const float half = 0.5f * t.length;
  float ds10 = read_only(c10 + 1) - s0, ds01 = read_only(c01 + 1) - s0, ds11 = read_only(c11 + 1) - s0;
  ds10 += (ds10 > half) ? -t.length : ((ds10 < -half) ? t.length : 0.f);
  ds01 += (ds01 > half) ? -t.length : ((ds01 < -half) ? t.length : 0.f);
  ds11 += (ds11 > half) ? -t.length : ((ds11 < -half) ? t.length : 0.f);
  float s = s0 + w10 * ds10 + w01 * ds01 + w11 * ds11;
  if (s < 0.f) s += t.length;
  if (s >= t.length) s -= t.length;
  r.e = e;
  r.s = s;
  r.d = outside ? -1.f : h - fabsf(e);
  return r;
}

// Progress from s_from to s_to along a closed centreline, wrapped into [-length/2, length/2).
RAMPPI_HD inline float track_progress(const TrackView& t, float s_from, float s_to) {
  float ds = s_to - s_from;
  const float half = 0.5f * t.length;
  if (ds >= half) ds -= t.length;
  if (ds < -half) ds += t.length;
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
  float dt;                // controller step DT, s
};

}  // namespace ramppi
