// Generated tile tracks: a closed, non-self-intersecting loop of square tiles drawn from a seed
// (docs/tracks.md, "Generated tracks"). `ramppi track generate` writes one as a track file;
// [world.track.generated] in a controller config makes one in place of world.track.
//
// The loop starts as a rectangle of tiles and grows by pushes: a straight run of the loop is
// moved one or two tiles sideways (outwards or inwards), onto free tiles, which keeps it closed
// and simple and adds 2 or 4 tiles, until the drawn size is reached. A push whose end enters a
// straight makes a chicane (two adjacent tiles turning opposite ways); a push of a two-tile run
// makes a hairpin (two adjacent tiles turning the same way, 180 degrees); either can be
// forbidden. Every draw comes from the project's Philox stream (seed, purpose scenario), as
// integers, so a seed gives the same track on every platform.
//
// Placement: the start tile is a straight in the middle of the longest straight run; the loop
// is turned so that it is driven in -y there, and placed so that the start line (the start
// tile's entry edge) has its midpoint at start_m. With the default start_m = [2.1, 1.8] that
// is where the paper's track has its start line, so the shipped configs' start state
// (2.22, 1.8, heading -90 deg) starts every generated track on its start line.
#pragma once
#include <string>
#include <vector>

#include "ramppi/settings.hpp"
#include "ramppi/sim/track.hpp"

namespace ramppi {

// [world.track.generated] and `ramppi track generate --set` (declared in track_generator.cpp).
struct GeneratedTrackSettings {
  long long seed = 1;
  int tiles_min = 20;  // size range of the loop, tiles (even)
  int tiles_max = 28;
  int extent_max_tiles = 7;  // the loop fits in this many tiles along x and along y
  bool chicanes = true;      // allow two adjacent tiles turning opposite ways
  bool hairpins = true;      // allow two adjacent tiles turning the same way (180 deg)
  float tile_m = 0.6f;       // the paper's tiles, corner radius and walls
  float corner_radius_m = 0.3f;
  float wall_m = 0.0522f;
  bool racing_line = true;  // the smoothed racing line as the centreline (as paper_raceline)
  std::vector<float> start_m{2.1f, 1.8f};  // midpoint of the start line, m
};
const Settings<GeneratedTrackSettings>& generated_track_settings();

// A generated loop: the move string starting at the start tile (tile [0, 0] of the move
// string, driven in -y), its placement, and what it holds.
struct GeneratedTrack {
  std::string moves;
  float origin_x = 0, origin_y = 0;  // lower-left corner of the start tile, m
  int straights = 0, turns = 0, hairpins = 0, chicanes = 0;
  int extent_x = 0, extent_y = 0;  // bounding box, tiles
  int attempts = 1;                // loops drawn until one met the settings
};

// Draws the loop of `settings.seed`. Throws ConfigError (naming the settings to change) when
// no loop meets the settings in 200 attempts.
GeneratedTrack generate_track_layout(const GeneratedTrackSettings& settings);

// The track file (TOML, docs/tracks.md) of a generated loop; comments say how it was made.
std::string generated_track_toml(const GeneratedTrack& track,
                                 const GeneratedTrackSettings& settings);

// The generated track of `settings` as the loader reads its file (parse_track of
// generated_track_toml), with Track::generated_toml set to that file's text.
Track make_generated_track(const GeneratedTrackSettings& settings);

}  // namespace ramppi
