// `ramppi track generate` (a generated tile track written as a track file) and
// `ramppi track check` (a track file loaded and described).
#include <fmt/format.h>

#include "commands.hpp"
#include "ramppi/config_overrides.hpp"
#include "ramppi/config_reader.hpp"
#include "ramppi/sim/text_files.hpp"
#include "ramppi/sim/track_generator.hpp"

namespace ramppi::cli {

namespace {

void describe(const Track& t, const std::string& file) {
  fmt::print(
      "{}: ok, track '{}': centreline {:.3f} m ({} points), walls from a {:.3f} m "
      "reference, half-width {:.4f} m\n",
      file, t.name, t.length, t.size(), t.wall_length,
      t.wall_half_width.empty() ? t.half_width.front() : t.wall_half_width.front());
  const Track::Pose p = t.pose_at(0.f);
  fmt::print("  start line at ({:.3f}, {:.3f}), heading {:.1f} deg\n", p.x, p.y,
             p.heading * 180.0 / 3.14159265358979323846);
}

}  // namespace

int cmd_track_generate(const TrackGenerateOptions& o) {
  // --set key=value into a [world.track.generated] table, read through its declaration.
  toml::table doc;
  for (const auto& kv : o.sets) {
    const detail::Override ov = detail::parse_override(kv);
    detail::set_path(doc, ov.path, ov.value(), "--set " + ov.path);
  }
  if (o.seed >= 0) detail::set_path(doc, "seed", toml::value<int64_t>(o.seed), "--seed");
  GeneratedTrackSettings s;
  detail::TableReader r(doc, "the command line (--seed, --set)", "world.track.generated");
  generated_track_settings().read(r, s, ValidateContext{0, 0});
  r.finish();
  const GeneratedTrack g = generate_track_layout(s);
  write_text(o.out, generated_track_toml(g, s));
  fmt::print(
      "wrote {}: {} tiles \"{}\" ({} straights, {} turns, {} hairpins, {} chicanes), "
      "{} x {} tiles\n",
      o.out, g.moves.size(), g.moves, g.straights, g.turns, g.hairpins, g.chicanes, g.extent_x,
      g.extent_y);
  describe(load_track(o.out), o.out);  // the file loads as any track file does
  return 0;
}

int cmd_track_check(const std::string& file) {
  detail::check_input_file(file, "track");
  describe(load_track(file), file);
  return 0;
}

}  // namespace ramppi::cli
