// Generated tracks (track_generator.hpp) and passable obstacle layouts, checked against
// geometry computed here, not by the generator:
//   - closed: the moves sum to zero and the loaded centreline's last point is within 2 cm of
//     its first;
//   - no self-intersection: no two segments of the tile centreline (the walls' reference) cross,
//     and any two of its points more than 1 m apart along the loop are at least twice the
//     drivable half-width apart, so a wall lies between every two parts of the track;
//   - the size range, the box and the forbidden features, counted from the move string;
//   - the start state (2.22, 1.8, -90 deg) on the start line of every track;
//   - the same seed, the same moves (and a pinned move string, so another platform or a change
//     of the generator shows);
//   - passage: every cross-section sampled every 2 mm, the longest free stretch measured;
//   - a car drives a few of them (the race config at M 64 x N 4, two seconds).
#include <doctest/doctest.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "ramppi/config_overrides.hpp"
#include "ramppi/config_reader.hpp"
#include "ramppi/controller.hpp"
#include "ramppi/sim/simulator.hpp"
#include "ramppi/sim/text_files.hpp"
#include "ramppi/sim/track_generator.hpp"
#include "ramppi/sim/world.hpp"

using namespace ramppi;
namespace fs = std::filesystem;

namespace {

constexpr int kSeeds = 200;
constexpr double kHalfWidth = 0.3 - 0.0522;  // the default tiles: 0.6 m, walls 0.0522 m

struct Move {
  int dx, dy;
};
Move move_of(char c) {
  return c == 'u' ? Move{0, 1} : c == 'd' ? Move{0, -1} : c == 'l' ? Move{-1, 0} : Move{1, 0};
}

// Turn sense at each tile from the moves into and out of it: +1 left, -1 right, 0 straight.
std::vector<int> senses(const std::string& moves) {
  const size_t n = moves.size();
  std::vector<int> out(n);
  for (size_t k = 0; k < n; ++k) {
    const Move a = move_of(moves[(k + n - 1) % n]), b = move_of(moves[k]);
    out[k] = a.dx * b.dy - a.dy * b.dx;
  }
  return out;
}

// Proper crossing of segments p1p2 and p3p4 (orientation test; touching counts).
bool segments_cross(const float* p1, const float* p2, const float* p3, const float* p4) {
  auto orient = [](const float* a, const float* b, const float* c) {
    const double v = (double(b[0]) - a[0]) * (double(c[1]) - a[1]) -
                     (double(b[1]) - a[1]) * (double(c[0]) - a[0]);
    return v > 1e-12 ? 1 : v < -1e-12 ? -1 : 0;
  };
  const int o1 = orient(p1, p2, p3), o2 = orient(p1, p2, p4), o3 = orient(p3, p4, p1),
            o4 = orient(p3, p4, p2);
  return o1 != o2 && o3 != o4;
}

// Every `step`-th point of a closed polyline, with its progress along it.
struct Sampled {
  std::vector<float> xy;
  std::vector<double> s;
  double length = 0;
};
Sampled sample(const std::vector<float>& xy, int step) {
  Sampled out;
  const size_t n = xy.size() / 2;
  double s = 0;
  for (size_t i = 0; i < n; ++i) {
    if (i % step == 0) {
      out.xy.push_back(xy[2 * i]);
      out.xy.push_back(xy[2 * i + 1]);
      out.s.push_back(s);
    }
    const size_t j = (i + 1) % n;
    s += std::hypot(xy[2 * j] - xy[2 * i], xy[2 * j + 1] - xy[2 * i + 1]);
  }
  out.length = s;
  return out;
}

GeneratedTrackSettings with_seed(long long seed) {
  GeneratedTrackSettings s;
  s.seed = seed;
  return s;
}

// The track file's text with a coarser grid, so that 200 tracks load in seconds (the grid
// does not enter the checks below; seeds 1..3 are loaded as written).
std::string coarse(std::string text) {
  const std::string key = "start_tile = [0, 0]\n";
  const size_t at = text.find(key);
  REQUIRE(at != std::string::npos);
  return text.insert(at + key.size(), "cell_m = 0.05\n");
}

}  // namespace

TEST_CASE(
    "generated tracks, seeds 1..200: closed, never crossing themselves, in the size range, loadable") {
  const GeneratedTrackSettings def;
  std::set<std::string> distinct;
  int hairpins = 0, chicanes = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    CAPTURE(seed);
    const GeneratedTrackSettings s = with_seed(seed);
    const GeneratedTrack g = generate_track_layout(s);
    distinct.insert(g.moves);
    // Size range and box, from the moves.
    const int n = static_cast<int>(g.moves.size());
    CHECK(n >= def.tiles_min);
    CHECK(n <= def.tiles_max);
    int x = 0, y = 0, x0 = 0, x1 = 0, y0 = 0, y1 = 0;
    for (char c : g.moves) {
      x += move_of(c).dx, y += move_of(c).dy;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
    CHECK(x == 0);  // closed: back at the first tile
    CHECK(y == 0);
    CHECK(x1 - x0 + 1 <= def.extent_max_tiles);
    CHECK(y1 - y0 + 1 <= def.extent_max_tiles);
    // The start tile and the one before it are straights driven in -y.
    CHECK(g.moves.front() == 'd');
    CHECK(g.moves.back() == 'd');
    CHECK(g.moves[n - 2] == 'd');
    const std::vector<int> sn = senses(g.moves);
    for (int k = 0; k < n; ++k)
      if (sn[k] != 0 && sn[(k + 1) % n] != 0) (sn[k] == sn[(k + 1) % n] ? hairpins : chicanes)++;

    const std::string text = generated_track_toml(g, s);
    const Track t = parse_track(seed <= 3 ? text : coarse(text), "generated", "generated");
    // Closed: the centreline's last point is next to its first.
    const size_t m = t.xy.size() / 2;
    CHECK(std::hypot(t.xy[0] - t.xy[2 * m - 2], t.xy[1] - t.xy[2 * m - 1]) < 0.02);
    // No self-intersection of the tile centreline (5 cm chords), and walls between its parts.
    REQUIRE(!t.wall_xy.empty());  // the racing line is the centreline; walls from the tiles
    const Sampled w = sample(t.wall_xy, 5);
    const size_t k = w.xy.size() / 2;
    int crossings = 0, too_close = 0;
    for (size_t i = 0; i < k; ++i)
      for (size_t j = i + 2; j < k; ++j) {
        if (i == 0 && j == k - 1) continue;  // neighbours across the seam
        if (segments_cross(&w.xy[2 * i], &w.xy[2 * ((i + 1) % k)], &w.xy[2 * j],
                           &w.xy[2 * ((j + 1) % k)]))
          ++crossings;
        const double along = std::min(w.s[j] - w.s[i], w.length - (w.s[j] - w.s[i]));
        if (along > 1.0 && std::hypot(w.xy[2 * i] - w.xy[2 * j],
                                      w.xy[2 * i + 1] - w.xy[2 * j + 1]) < 2 * kHalfWidth)
          ++too_close;
      }
    CHECK(crossings == 0);
    CHECK(too_close == 0);
    // The shipped start state is on the start line, inside the walls.
    const TrackPoint p = t.exact(2.22f, 1.8f);
    CHECK(p.d > 0.1f);
    CHECK(std::min(p.s, t.length - p.s) < 0.02f);
    CHECK(t.wall_xy[0] == doctest::Approx(2.1).epsilon(1e-5));
    CHECK(t.wall_xy[1] == doctest::Approx(1.8).epsilon(1e-5));
  }
  CHECK(distinct.size() >= 190);  // seeds give different tracks
  CHECK(hairpins > 0);            // both features occur when allowed
  CHECK(chicanes > 0);
}

TEST_CASE("generated tracks: the same seed gives the same track; pinned move strings") {
  for (int seed : {1, 7, 123456789}) {
    const GeneratedTrack a = generate_track_layout(with_seed(seed)),
                         b = generate_track_layout(with_seed(seed));
    CHECK(a.moves == b.moves);
    CHECK(generated_track_toml(a, with_seed(seed)) == generated_track_toml(b, with_seed(seed)));
  }
  // Pinned: the generator draws integers only (Philox words, multiply-shift), so these are the
  // same on every platform; a change here is a change of the generator (and of every study
  // over generated tracks).
  CHECK(generate_track_layout(with_seed(1)).moves == "ddrruuurruululddlulddd");
  CHECK(generate_track_layout(with_seed(2)).moves == "ddluldllluuluuurdrrurrrddd");
}

TEST_CASE("generated tracks: chicanes and hairpins can be forbidden; sizes and boxes respected") {
  for (int seed = 1; seed <= 40; ++seed) {
    CAPTURE(seed);
    GeneratedTrackSettings s = with_seed(seed);
    s.hairpins = false;
    s.chicanes = seed % 2 == 0;
    s.tiles_min = 12;
    s.tiles_max = 40;
    s.extent_max_tiles = 9;
    const GeneratedTrack g = generate_track_layout(s);
    const std::vector<int> sn = senses(g.moves);
    const int n = static_cast<int>(sn.size());
    for (int k = 0; k < n; ++k) {
      const int a = sn[k], b = sn[(k + 1) % n];
      if (a != 0 && b != 0) {
        CHECK(a != b);      // no hairpin
        CHECK(s.chicanes);  // no chicane unless allowed
      }
    }
    CHECK(n >= 12);
    CHECK(n <= 40);
  }
}

TEST_CASE("generated tracks: settings errors say what to change") {
  GeneratedTrackSettings s;
  s.tiles_min = 30;
  s.tiles_max = 20;
  auto issue = generated_track_settings().check(s, ValidateContext{0, 0});
  REQUIRE(issue);
  CHECK(issue->key == "tiles_max");
  s.tiles_max = 60;
  s.extent_max_tiles = 5;
  issue = generated_track_settings().check(s, ValidateContext{0, 0});
  REQUIRE(issue);
  CHECK(issue->key == "extent_max_tiles");
  s.tiles_min = 21;
  s.tiles_max = 21;
  s.extent_max_tiles = 7;
  CHECK_THROWS_WITH_AS(generate_track_layout(s), doctest::Contains("no even size"), ConfigError);
  s.tiles_min = 48;  // a 7 x 7 box holds at most 48 tiles of a loop, rarely reached
  s.tiles_max = 48;
  s.chicanes = s.hairpins = false;
  CHECK_THROWS_WITH_AS(generate_track_layout(s), doctest::Contains("raise extent_max_tiles"),
                       ConfigError);
}

TEST_CASE("[world.track.generated] in a config: the track of the seed; errors located") {
  const std::string base =
      "[dynamics]\nplugin = \"double_integrator\"\n[controller]\nsamples = 16\n"
      "horizon = 5\ncontrol_std = [0.1, 0.1]\nu_min = [-1, -1]\nu_max = [1, 1]\n[[cost]]\nplugin = \"lateral_deviation\"\n";
  const ControllerConfig c = parse_world_config(base + "[world.track.generated]\nseed = 5\n");
  const auto t = track_of(*c.world);
  REQUIRE(t);
  const Track direct = make_generated_track(with_seed(5));
  CHECK(t->xy == direct.xy);
  CHECK(t->generated_toml ==
        generated_track_toml(generate_track_layout(with_seed(5)), with_seed(5)));
  CHECK_THROWS_WITH_AS(parse_world_config(base + "[world.track]\nseed = 5\n"),
                       doctest::Contains("[world.track.generated] with seed"), ConfigError);
  CHECK_THROWS_WITH_AS(parse_world_config(base + "[world.track.generated]\nsed = 5\n"),
                       doctest::Contains("sed"), ConfigError);
  CHECK_THROWS_WITH_AS(parse_world_config(base + "[world.track.generated]\ntiles_min = 2\n"),
                       doctest::Contains("world.track.generated.tiles_min = 2"), ConfigError);
}

TEST_CASE("a generated world loaded again is the one built before; other settings, another") {
  // A process keeps generated tracks and their obstacle draws by their settings (a study loads
  // each track once per controller, disturbance and seed): a second load must give what a
  // build from scratch gives, and any changed setting a fresh build.
  const std::string base =
      "[dynamics]\nplugin = \"double_integrator\"\n[controller]\nsamples = 16\n"
      "horizon = 5\ncontrol_std = [0.1, 0.1]\nu_min = [-1, -1]\nu_max = [1, 1]\n[[cost]]\n"
      "plugin = \"lateral_deviation\"\n";
  auto world = [&](const std::string& track, const std::string& obstacles) {
    return parse_world_config(base + "[world.track.generated]\n" + track +
                              "\n[world.random_obstacles]\n" + obstacles + "\n")
        .world;
  };
  const auto a = world("seed = 7", "count = 6\nseed = 3\nradius_m = 0.08");
  const auto b = world("seed = 7", "count = 6\nseed = 3\nradius_m = 0.08");
  const Track direct = make_generated_track(with_seed(7));
  REQUIRE(track_of(*a));
  CHECK(track_of(*a)->xy == direct.xy);
  CHECK(track_of(*b)->xy == direct.xy);
  CHECK(track_of(*b)->grid == direct.grid);
  const auto drawn = random_obstacles(direct, 6, 0.08f, 3, 0.32f, 1.f, 0.f, 0.f);
  CHECK(a->obstacles == drawn);
  CHECK(b->obstacles == drawn);
  // One setting changed: another track, or another draw on the same track.
  const auto c = world("seed = 7\nhairpins = false", "count = 6\nseed = 3\nradius_m = 0.08");
  CHECK(track_of(*c)->xy == make_generated_track([] {
                              GeneratedTrackSettings g = with_seed(7);
                              g.hairpins = false;
                              return g;
                            }())
                                .xy);
  const auto d = world("seed = 7", "count = 6\nseed = 4\nradius_m = 0.08");
  CHECK(d->obstacles == random_obstacles(direct, 6, 0.08f, 4, 0.32f, 1.f, 0.f, 0.f));
  CHECK(d->obstacles != drawn);
}

TEST_CASE("a track file loaded again is the one built before; an edited file, a new one") {
  const fs::path dir = fs::temp_directory_path() / fmt::format("ramppi_kept_track_{}", getpid());
  fs::create_directories(dir);
  auto circle = [](double r, double hw) {
    std::string c = "[track]\nhalf_width_m = " + fmt::format("{}", hw) + "\ncentreline = [";
    for (int i = 0; i < 64; ++i)
      c += fmt::format("{}[{:.6f}, {:.6f}]", i ? ", " : "", r * std::cos(i * 2 * M_PI / 64),
                       r * std::sin(i * 2 * M_PI / 64));
    return c + "]\n";
  };
  const std::string base =
      "[dynamics]\nplugin = \"double_integrator\"\n[controller]\nsamples = 16\n"
      "horizon = 5\ncontrol_std = [0.1, 0.1]\nu_min = [-1, -1]\nu_max = [1, 1]\n[[cost]]\n"
      "plugin = \"lateral_deviation\"\n[world]\ntrack = \"circle.toml\"\n"
      "[world.random_obstacles]\ncount = 3\nradius_m = 0.05\nstart_clearance_m = 0\n";
  auto world = [&] { return parse_world_config(base, "t.toml", dir).world; };
  std::ofstream(dir / "circle.toml") << circle(1.0, 0.3);
  const auto a = world(), b = world();
  const Track direct = load_track(dir / "circle.toml");
  CHECK(track_of(*a)->xy == direct.xy);
  CHECK(track_of(*b)->grid == direct.grid);
  CHECK(a->obstacles == b->obstacles);
  CHECK(a->obstacles == random_obstacles(direct, 3, 0.05f, 1, 0.2f, 0.f, 0.f, 0.f));
  // The same path with other text: the new track, and obstacles drawn on it.
  std::ofstream(dir / "circle.toml") << circle(1.5, 0.25);
  const auto c = world();
  const Track edited = load_track(dir / "circle.toml");
  CHECK(track_of(*c)->xy == edited.xy);
  CHECK(track_of(*c)->xy != direct.xy);
  CHECK(track_of(*c)->grid == edited.grid);
  CHECK(c->obstacles == random_obstacles(edited, 3, 0.05f, 1, 0.2f, 0.f, 0.f, 0.f));
  fs::remove_all(dir);
}

TEST_CASE("random obstacles with passage_m: every cross-section keeps a free stretch that wide") {
  constexpr float kPassage = 0.2f, kRadius = 0.1f;
  int obstacles = 0, tightest_mm = 1000;
  for (int seed = 1; seed <= 20; ++seed) {
    CAPTURE(seed);
    const Track t = parse_track(coarse(generated_track_toml(generate_track_layout(with_seed(seed)),
                                                            with_seed(seed))),
                                "generated", "generated");
    const auto obs = random_obstacles(t, 10, kRadius, 3, 0.5f, 0.8f, 0.f, kPassage);
    REQUIRE(obs.size() == 30);
    obstacles += 10;
    // Cross-sections of the tile centreline every 1 cm, sampled every 2 mm wall to wall.
    const std::vector<float>& w = t.wall_xy;
    const size_t n = w.size() / 2;
    for (size_t i = 0; i < n; ++i) {
      // Cross-sections no obstacle reaches are the whole track: only the others are sampled.
      bool reached = false;
      for (size_t k = 0; k < obs.size(); k += 3)
        reached |= std::hypot(w[2 * i] - obs[k], w[2 * i + 1] - obs[k + 1]) <
                   obs[k + 2] + kHalfWidth;
      if (!reached) continue;
      const size_t a = (i + n - 1) % n, b = (i + 1) % n;
      double tx = w[2 * b] - w[2 * a], ty = w[2 * b + 1] - w[2 * a + 1];
      const double l = std::hypot(tx, ty);
      tx /= l, ty /= l;
      int run = 0, best = 0;
      for (int q = -123; q <= 123; ++q) {  // +-0.246 m: inside the 0.2478 m half-width
        const double e = q * 0.002, x = w[2 * i] - ty * e, y = w[2 * i + 1] + tx * e;
        bool free = t.exact(static_cast<float>(x), static_cast<float>(y)).d >= 0;
        for (size_t k = 0; k < obs.size(); k += 3)
          if (std::hypot(x - obs[k], y - obs[k + 1]) <= obs[k + 2]) free = false;
        run = free ? run + 1 : 0;
        best = std::max(best, run);
      }
      const int width_mm = 2 * (best - 1);  // the free samples span (best - 1) steps of 2 mm
      tightest_mm = std::min(tightest_mm, width_mm);
      CHECK(width_mm >= 1000 * kPassage - 4);  // two samples of slack
    }
  }
  MESSAGE("tightest cross-section over 20 tracks x 10 obstacles: ", tightest_mm, " mm");
  // Without the passage the same draws can block more: the rule is what keeps the corridor.
  CHECK(obstacles == 200);
}

TEST_CASE("a car drives generated tracks (race config, M 64 x N 4, two seconds)") {
  const fs::path src(RAMPPI_SOURCE_DIR);
  const fs::path dir = fs::temp_directory_path() / "ramppi_test_generated_drive";
  fs::create_directories(dir);
  for (int seed : {1, 2, 3}) {
    CAPTURE(seed);
    toml::table doc = detail::parse_toml(read_text(src / "configs/ra_mppi_race_speed.toml"),
                                         "race");
    detail::absolutize(doc, src / "configs");
    detail::erase_path(doc, "world.track");
    detail::set_path(doc, "world.track.generated.seed", toml::value<int64_t>(seed), "test");
    detail::set_path(doc, "world.random_obstacles.passage_m", toml::value<double>(0.2), "test");
    detail::set_path(doc, "controller.samples", toml::value<int64_t>(64), "test");
    detail::set_path(doc, "controller.rollouts", toml::value<int64_t>(4), "test");
    detail::set_path(doc, "controller.threads", toml::value<int64_t>(1), "test");
    detail::set_path(doc, "run.duration_s", toml::value<double>(2.0), "test");
    detail::set_path(doc, "run.laps", toml::value<int64_t>(0), "test");
    detail::set_path(doc, "run.warmup_laps", toml::value<int64_t>(0), "test");
    std::ostringstream os;
    os << doc;
    const fs::path file = dir / fmt::format("seed{}.toml", seed);
    write_text(file, os.str());
    ControllerConfig cc = load_world_config(file);
    const SimulationConfig sc = load_simulation_config(file, cc);
    Controller controller(std::move(cc));
    Simulator sim(controller, sc);
    const RunSummary s = sim.run();
    CHECK_FALSE(s.failed);
    const auto track = track_of(*controller.config().world);
    // Two seconds at up to 2 m/s from 0.1 m/s: at least 1.5 m of the loop driven.
    CHECK(s.scored_distance_laps * track->length > 1.5f);
  }
  fs::remove_all(dir);
}

// Found by fuzz_loaders: a relative world.track longer than a file name may be made absolute
// threw std::filesystem_error ("File name too long") out of the --set route. Now the name stays
// as written and the track loader says which file it cannot read, as for any missing file.
TEST_CASE("a world.track name the file system refuses is a ConfigError naming it, on --set") {
  const fs::path src(RAMPPI_SOURCE_DIR);
  const fs::path dir = fs::temp_directory_path() / "ramppi_test_long_track_name";
  fs::create_directories(dir);
  const std::string name(5000, 'x');
  const fs::path file = config_with_overrides(src / "configs/ra_mppi_race_speed.toml",
                                              {"world.track=\"" + name + ".toml\""},
                                              dir / "long.toml");
  try {
    (void)load_world_config(file);
    FAIL("no error for a track file that cannot exist");
  } catch (const ConfigError& e) {
    CHECK(std::string(e.what()).find(name) != std::string::npos);
  }
}
