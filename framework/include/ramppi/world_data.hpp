// The host-side owner of the world the costs and the simulator see: a track and obstacles.
#pragma once
#include <memory>
#include <vector>

#include "sdk/world.hpp"

namespace ramppi {

struct Track;  // track.hpp

struct WorldData {
  std::shared_ptr<const Track> track;  // null: no track (then the track costs are 0 and progress is c4)
  std::vector<float> obstacles;        // x, y, r triples, m

  int n_obstacles() const { return static_cast<int>(obstacles.size() / 3); }
  World view() const;  // plain pointers into this object; valid while it lives
};

}  // namespace ramppi
