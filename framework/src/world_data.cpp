#include "ramppi/world_data.hpp"

namespace ramppi {

TrackView TrackGrid::view() const {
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

World WorldData::view() const {
  World w{};
  if (track) w.track = track->view();
  w.obstacles = obstacles.empty() ? nullptr : obstacles.data();
  w.n_obstacles = n_obstacles();
  return w;
}

}  // namespace ramppi
