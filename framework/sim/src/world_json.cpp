// world.json (world.hpp): what the plots draw.
#include <fmt/format.h>

#include <cmath>

#include "ramppi/sim/text_files.hpp"
#include "ramppi/sim/world.hpp"

namespace ramppi {

std::string world_json(const WorldData& world) {
  std::string o = "{\n";
  const std::shared_ptr<const Track> track = track_of(world);
  if (const Track* t = track.get()) {
    o += fmt::format("  \"track\": {{\n    \"name\": \"{}\",\n    \"length_m\": {:.4f},\n",
                     json_escape(t->name), t->length);
    o += fmt::format("    \"centreline\": {},\n", json_floats(t->xy));
    o += fmt::format("    \"left\": {},\n", json_floats(t->boundary(true)));
    o += fmt::format("    \"right\": {},\n", json_floats(t->boundary(false)));
    // The start/finish line: across the track at s = 0, to the walls on both sides.
    const Track::Pose p = t->pose_at(0.f);
    const float nx = -std::sin(p.heading), ny = std::cos(p.heading);
    float wl = 0.3f, wr = 0.3f;
    if (!t->left_width.empty()) wl = t->left_width[0], wr = t->right_width[0];
    o += fmt::format("    \"start_line\": [{:.5g}, {:.5g}, {:.5g}, {:.5g}],\n", p.x + wl * nx,
                     p.y + wl * ny, p.x - wr * nx, p.y - wr * ny);
    o += fmt::format("    \"start_heading_rad\": {:.5g}\n  }},\n", p.heading);
  } else {
    o += "  \"track\": null,\n";
  }
  o += "  \"obstacles\": [";
  for (int i = 0; i < world.n_obstacles(); ++i)
    o += fmt::format("{}[{:.5g}, {:.5g}, {:.5g}]", i ? ", " : "", world.obstacles[3 * i],
                     world.obstacles[3 * i + 1], world.obstacles[3 * i + 2]);
  return o + "]\n}\n";
}

}  // namespace ramppi
