// The world the costs see, owned on the host: the track as its (e, s, h) grid, and obstacles.
//
// The controller needs only this grid (sdk/world.hpp's TrackView queries it); where the grid
// comes from (a tile track, a centreline, a map of the user's own) is the caller's business: the
// simulation library builds it from track files (ramppi/sim/track.hpp), an application may fill
// one from its own map.
#pragma once
#include <memory>
#include <vector>

#include "sdk/world.hpp"

namespace ramppi {

struct TrackGrid {
  std::vector<float> grid;  // [ny][nx][3] = (e, s, h) at cell centres, as sdk/world.hpp describes
  int nx = 0, ny = 0;
  float x0 = 0, y0 = 0;     // lower-left corner of the grid, m
  float cell = 0.01f;       // grid cell, m
  float length = 0;         // centreline length, m

  TrackView view() const;   // points into grid; valid while this object lives unchanged
  virtual ~TrackGrid() = default;  // the simulation's Track derives from it
};

struct WorldData {
  std::shared_ptr<const TrackGrid> track;  // null: no track (the track costs are 0, progress is c4)
  std::vector<float> obstacles;            // x, y, r triples, m

  int n_obstacles() const { return static_cast<int>(obstacles.size() / 3); }
  World view() const;  // plain pointers into this object; valid while it lives
};

}  // namespace ramppi
