// Track geometry: tile and centreline tracks, the (e, s, h) grid against the exact query,
// the seam, sign conventions, the paper's start state, random obstacles, file errors.
//
// Tolerances (measured values in docs/tracks.md):
//   - grid vs exact, inside the track (exact d > 2 mm):
//       e within 1 mm;
//       d within 1 mm where d < 0.1 m (the walls' neighbourhood, where boundary costs act) and
//       within cell/2 + 1 mm elsewhere (d has ridges on the centreline / wall reference, where
//       bilinear interpolation cuts the corner: never within 0.1 m of a wall);
//       s within 1 mm on smooth centrelines (circle, oval), within 1 cm on tile tracks
//       (s has steep gradients and gradient jumps next to the inner corners of the turns) and
//       3 mm where d > 0.05; on the racing line, s is discontinuous where a point lies beyond
//       the line's centre of curvature (radius 0.17 m at the tightest), so cells whose corners
//       span more than 3 cm of progress are skipped there.
//   - closed forms: tile centreline length 12.85487 m within 1 mm (1 cm chords on the arcs
//     measure 0.25 mm short); circle d, e, s within 0.2 mm (exact) and 1 mm (grid).
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "ramppi/sim/track.hpp"

using namespace ramppi;

namespace {

const char* kPaperMoves = "uuurrullurrrdddddluulddl";
constexpr double kPiD = 3.14159265358979323846;

std::filesystem::path source_dir() { return std::filesystem::path(RAMPPI_SOURCE_DIR); }
std::filesystem::path track_file(const char* name) {
  return source_dir() / "configs" / "tracks" / name;
}

TileTrackOptions paper_options() {
  TileTrackOptions o;
  o.start_tile_i = 3;
  o.start_tile_j = 2;
  return o;
}

float wrap_ds(const Track& t, float a, float b) { return std::fabs(track_progress(t.view(), a, b)); }

struct GridErrors {
  int inside = 0, skipped = 0;
  double e = 0, d_near = 0, d_all = 0, s_all = 0, s_far = 0;
};

// Random points in the grid's interior (where track_query interpolates); compares grid and exact.
GridErrors grid_vs_exact(const Track& t, int n, bool skip_s_jumps) {
  GridErrors g;
  std::mt19937 rng(12345);
  std::uniform_real_distribution<float> ux(t.x0 + t.cell, t.x0 + (t.nx - 1) * t.cell);
  std::uniform_real_distribution<float> uy(t.y0 + t.cell, t.y0 + (t.ny - 1) * t.cell);
  const TrackView v = t.view();
  for (int k = 0; k < n; ++k) {
    const float x = ux(rng), y = uy(rng);
    const TrackPoint a = t.exact(x, y);
    if (a.d <= 0.002f) continue;
    const TrackPoint b = track_query(v, x, y);
    ++g.inside;
    g.e = std::max(g.e, static_cast<double>(std::fabs(a.e - b.e)));
    const double dd = std::fabs(a.d - b.d);
    g.d_all = std::max(g.d_all, dd);
    if (a.d < 0.1f) g.d_near = std::max(g.d_near, dd);
    if (skip_s_jumps) {
      const int i = static_cast<int>((x - t.x0) / t.cell - 0.5f);
      const int j = static_cast<int>((y - t.y0) / t.cell - 0.5f);
      float sc[4];
      for (int q = 0; q < 4; ++q)
        sc[q] = t.exact(t.x0 + (i + q % 2 + 0.5f) * t.cell, t.y0 + (j + q / 2 + 0.5f) * t.cell).s;
      float span = 0;
      for (int p = 0; p < 4; ++p)
        for (int q = 0; q < 4; ++q) span = std::max(span, wrap_ds(t, sc[p], sc[q]));
      if (span > 0.03f) {
        ++g.skipped;
        continue;
      }
    }
    const double ds = wrap_ds(t, a.s, b.s);
    g.s_all = std::max(g.s_all, ds);
    if (a.d > 0.05f) g.s_far = std::max(g.s_far, ds);
  }
  return g;
}

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "ramppi_test_track";
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::ofstream(p) << text;
  return p;
}

// The ConfigError message of loading `text`, or "" when it loads.
std::string load_error(const std::string& name, const std::string& text, std::string* path = nullptr) {
  const auto p = write_temp(name, text);
  if (path) *path = p.string();
  try {
    load_track(p);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// "file:line:col: ..." with the given line and a numeric column.
bool at_line(const std::string& msg, const std::string& file, int line) {
  const std::string head = file + ":" + std::to_string(line) + ":";
  if (msg.rfind(head, 0) != 0) return false;
  size_t k = head.size(), digits = 0;
  while (k < msg.size() && std::isdigit(static_cast<unsigned char>(msg[k]))) ++k, ++digits;
  return digits > 0 && k < msg.size() && msg[k] == ':';
}

}  // namespace

TEST_CASE("tile track length: 12 straights * 0.6 + 12 quarter arcs * (pi/2 * 0.3) = 12.85 m") {
  const double closed = 12 * 0.6 + 12 * (kPiD / 2 * 0.3);
  CHECK(tile_centreline_length(kPaperMoves, 0.6f, 0.3f) == doctest::Approx(closed).epsilon(1e-6));
  const Track t = make_tile_track(kPaperMoves, paper_options());
  CHECK(std::fabs(t.length - closed) < 1e-3);
  CHECK(t.xy.size() == 2 * t.half_width.size());
  CHECK(t.grid.size() == static_cast<size_t>(3) * t.nx * t.ny);
  for (float h : t.half_width) CHECK(h == doctest::Approx(0.3 - 0.0522).epsilon(1e-4));

  // Corner radius below tile / 2: straight stubs + arc in each turn.
  TileTrackOptions o = paper_options();
  o.corner_radius_m = 0.2f;
  const double closed2 = 12 * 0.6 + 12 * (2 * (0.3 - 0.2) + kPiD / 2 * 0.2);
  CHECK(tile_centreline_length(kPaperMoves, 0.6f, 0.2f) == doctest::Approx(closed2).epsilon(1e-6));
  CHECK(std::fabs(make_tile_track(kPaperMoves, o).length - closed2) < 1e-3);

  // Four turns around one corner make a circle of radius 0.3 m.
  TileTrackOptions c;
  const Track ring = make_tile_track("urdl", c);
  CHECK(std::fabs(ring.length - 2 * kPiD * 0.3) < 1e-3);
}

TEST_CASE("paper track: the authors' start state (2.22, 1.8, -90 deg) is on the start line") {
  const Track t = load_track(track_file("paper.toml"));
  CHECK(t.name == "paper");
  CHECK(std::fabs(t.length - 12.8549) < 1e-3);
  const Track::Pose p0 = t.pose_at(0.f);
  CHECK(p0.x == doctest::Approx(2.1).epsilon(1e-5));
  CHECK(p0.y == doctest::Approx(1.8).epsilon(1e-5));
  CHECK(p0.heading == doctest::Approx(-kPiD / 2).epsilon(1e-4));
  for (const TrackPoint& q : {t.exact(2.22f, 1.8f), track_query(t.view(), 2.22f, 1.8f)}) {
    CHECK(wrap_ds(t, q.s, 0.f) < 1e-3);
    CHECK(q.e == doctest::Approx(0.12).epsilon(1e-2));
    CHECK(q.d == doctest::Approx(0.2478 - 0.12).epsilon(1e-2));
  }
  // Driving -y from the start increases s.
  const TrackPoint ahead = t.exact(2.22f, 1.7f);
  CHECK(track_progress(t.view(), 0.f, ahead.s) == doctest::Approx(0.1).epsilon(1e-3));
  // The file and the API agree.
  const Track api = make_tile_track(kPaperMoves, paper_options());
  CHECK(api.length == doctest::Approx(t.length));
  CHECK(api.grid.size() == t.grid.size());
}

TEST_CASE("racing line: shorter than the tile centreline, walls from the tiles") {
  const Track r = load_track(track_file("paper_raceline.toml"));
  const Track t = load_track(track_file("paper.toml"));
  MESSAGE("tile centreline " << t.length << " m, racing line " << r.length << " m");
  CHECK(r.length > 10.8f);
  CHECK(r.length < 11.0f);
  CHECK(!r.wall_xy.empty());
  CHECK(r.wall_length == doctest::Approx(t.length));
  // The start state: on the start line, the same wall distance as on the tile track.
  const TrackPoint q = r.exact(2.22f, 1.8f);
  CHECK(wrap_ds(r, q.s, 0.f) < 0.01);
  CHECK(q.d == doctest::Approx(0.1278).epsilon(1e-2));
  const Track::Pose p0 = r.pose_at(0.f);
  CHECK(p0.y == doctest::Approx(1.8).epsilon(1e-4));
  // The walls are the tile walls: both tracks put d = 0 on them.
  for (bool left : {true, false}) {
    const std::vector<float> b = t.boundary(left);
    for (size_t i = 0; i < b.size(); i += 2 * 7) {
      CHECK(std::fabs(t.exact(b[i], b[i + 1]).d) < 1e-3);
      CHECK(std::fabs(r.exact(b[i], b[i + 1]).d) < 1e-3);
    }
  }
  // The line stays inside the walls by the margin, and its side widths add up to the track.
  for (int i = 0; i < r.size(); ++i) {
    CHECK(r.exact(r.xy[2 * i], r.xy[2 * i + 1]).d >= 0.05f - 1e-4f);
    CHECK(r.left_width[i] >= 0.05f - 1e-3f);
    CHECK(r.right_width[i] >= 0.05f - 1e-3f);
    CHECK(r.half_width[i] == std::min(r.left_width[i], r.right_width[i]));
    if (i % 50 == 0) CHECK(std::fabs(r.left_width[i] + r.right_width[i]) >= 2 * 0.2478f - 2e-3f);
  }
}

TEST_CASE("grid query vs exact query at random points") {
  SUBCASE("tile centreline") {
    const Track t = load_track(track_file("paper.toml"));
    const GridErrors g = grid_vs_exact(t, 40000, false);
    CHECK(g.inside > 15000);
    CHECK(g.e < 1e-3);
    CHECK(g.d_near < 1e-3);
    CHECK(g.d_all < t.cell / 2 + 1e-3);
    CHECK(g.s_all < 0.01);
    CHECK(g.s_far < 3e-3);
  }
  SUBCASE("racing line") {
    const Track t = load_track(track_file("paper_raceline.toml"));
    const GridErrors g = grid_vs_exact(t, 40000, true);
    CHECK(g.inside > 15000);
    MESSAGE("racing line: " << g.skipped << " of " << g.inside
                            << " inside points skipped at progress jumps");
    CHECK(g.skipped < g.inside / 50);
    CHECK(g.e < 2e-3);
    CHECK(g.d_near < 1e-3);
    CHECK(g.d_all < t.cell / 2 + 1e-3);
    CHECK(g.s_all < 0.01);
  }
  SUBCASE("oval") {
    const Track t = load_track(track_file("oval.toml"));
    const GridErrors g = grid_vs_exact(t, 40000, false);
    CHECK(g.inside > 10000);
    CHECK(g.e < 1e-3);
    CHECK(g.d_all < 1e-3);
    CHECK(g.s_all < 1e-3);
  }
  SUBCASE("outside the grid: 1 m outside, by world.hpp's convention") {
    const Track t = load_track(track_file("paper.toml"));
    CHECK(track_query(t.view(), t.x0 - 1.f, 1.f).d == -1.f);
    CHECK(t.exact(t.x0 - 1.f, 1.f).d < -0.5f);  // the exact query is exact everywhere
  }
}

TEST_CASE("s is continuous across the start/finish seam") {
  const Track t = load_track(track_file("paper.toml"));
  const TrackView v = t.view();
  for (float x = 1.9f; x <= 2.301f; x += 0.05f) {
    float prev = track_query(v, x, 1.85f).s;
    float total = 0;
    for (float y = 1.848f; y >= 1.75f; y -= 0.002f) {
      const float s = track_query(v, x, y).s;
      CHECK(s >= 0.f);
      CHECK(s < t.length);
      const float step = track_progress(v, prev, s);
      CHECK(step > 0.f);      // driving -y: s increases, no jump at the seam
      CHECK(step < 0.0025f);
      total += step;
      prev = s;
    }
    CHECK(total == doctest::Approx(0.1).epsilon(0.02));
    CHECK(wrap_ds(t, track_query(v, x, 1.8f).s, 0.f) < 1e-3);
  }
}

TEST_CASE("e is positive left of the driving direction") {
  const Track t = load_track(track_file("paper.toml"));
  // Column 3 is driven -y: left is +x.
  CHECK(t.exact(2.2f, 1.5f).e == doctest::Approx(0.1).epsilon(1e-3));
  CHECK(t.exact(2.0f, 1.5f).e == doctest::Approx(-0.1).epsilon(1e-3));
  // The top row (tiles (1..2, 5)) is driven +x: left is +y.
  CHECK(t.exact(1.5f, 3.4f).e == doctest::Approx(0.1).epsilon(1e-3));
  CHECK(track_query(t.view(), 1.5f, 3.4f).e == doctest::Approx(0.1).epsilon(1e-2));
  // Driving the moves backwards flips the sign.
  TileTrackOptions o = paper_options();
  o.reverse = true;
  o.start_tile_j = 3;  // entered from below when driving backwards
  const Track r = make_tile_track(kPaperMoves, o);
  CHECK(r.length == doctest::Approx(t.length).epsilon(1e-5));
  CHECK(r.exact(2.2f, 1.5f).e == doctest::Approx(-0.1).epsilon(1e-3));
  CHECK(r.pose_at(0.f).heading == doctest::Approx(kPiD / 2).epsilon(1e-4));
  CHECK(r.pose_at(0.f).y == doctest::Approx(1.8).epsilon(1e-5));
}

TEST_CASE("circle: d, e, s in closed form") {
  const double R = 1.0, cx = 0.5, cy = -0.2, hw = 0.3;
  const int n = 629;  // about 1 cm
  std::vector<float> xy;
  for (int k = 0; k < n; ++k) {
    const double a = 2 * kPiD * k / n;
    xy.push_back(static_cast<float>(cx + R * std::cos(a)));
    xy.push_back(static_cast<float>(cy + R * std::sin(a)));
  }
  const Track t = make_track_from_centreline(xy, {static_cast<float>(hw)}, 0.01f, "circle");
  CHECK(std::fabs(t.length - 2 * kPiD * R) < 1e-4);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ur(R - 0.45, R + 0.45), ua(0, 2 * kPiD);
  int checked = 0;
  for (int k = 0; k < 3000; ++k) {
    const double r = ur(rng), a = ua(rng);
    const float x = static_cast<float>(cx + r * std::cos(a)), y = static_cast<float>(cy + r * std::sin(a));
    const double e = R - r;  // counter-clockwise: the centre is on the left
    const double d = hw - std::fabs(e);
    const double s = R * a;
    const TrackPoint p = t.exact(x, y);
    CHECK(std::fabs(p.e - e) < 2e-4);
    CHECK(std::fabs(p.d - d) < 2e-4);
    CHECK(wrap_ds(t, p.s, static_cast<float>(s)) < 2e-4);
    const TrackPoint g = track_query(t.view(), x, y);
    CHECK(std::fabs(g.e - e) < 1e-3);
    CHECK(std::fabs(g.d - d) < 1e-3);
    CHECK(wrap_ds(t, g.s, static_cast<float>(s)) < 1e-3);
    ++checked;
  }
  CHECK(checked == 3000);
  // Obstacles on a circle: on the track, clear of the start.
  const auto obs = random_obstacles(t, 5, 0.1f, 3, 0.3f, 0.5f, 0.05f);
  REQUIRE(obs.size() == 15);
  for (size_t i = 0; i < obs.size(); i += 3) {
    const double r = std::hypot(obs[i] - cx, obs[i + 1] - cy);
    CHECK(std::fabs(r - R) <= hw - 0.05 + 1e-4);
  }
}

TEST_CASE("oval.toml: an ellipse through a spline") {
  const Track t = load_track(track_file("oval.toml"));
  const double a = 1.5, b = 0.9;
  const double ramanujan = kPiD * (3 * (a + b) - std::sqrt((3 * a + b) * (a + 3 * b)));
  CHECK(std::fabs(t.length - ramanujan) < 2e-3);
  const TrackPoint p = t.exact(1.5f, 0.f);
  CHECK(std::fabs(p.e) < 1e-4);
  CHECK(p.d == doctest::Approx(0.3).epsilon(1e-3));
  CHECK(wrap_ds(t, p.s, 0.f) < 1e-4);
  CHECK(t.pose_at(0.f).heading == doctest::Approx(kPiD / 2).epsilon(1e-3));
  CHECK(t.exact(1.3f, 0.f).e == doctest::Approx(0.2).epsilon(1e-3));  // inside = left (CCW)
  CHECK(t.exact(0.f, 0.9f).s == doctest::Approx(ramanujan / 4).epsilon(1e-3));
}

TEST_CASE("random obstacles: count, spacing, on the track, clear of the start, by seed") {
  const Track t = load_track(track_file("paper.toml"));
  const Track r = load_track(track_file("paper_raceline.toml"));
  for (const Track* tr : {&t, &r}) {
    const float spacing = 0.4f, clearance = 1.0f, margin = 0.05f;
    const auto a = random_obstacles(*tr, 10, 0.1f, 42, spacing, clearance, margin);
    REQUIRE(a.size() == 30);
    for (size_t i = 0; i < a.size(); i += 3) {
      CHECK(a[i + 2] == 0.1f);
      const TrackPoint p = tr->exact(a[i], a[i + 1]);
      CHECK(p.d >= margin);
      CHECK(std::min(p.s, tr->length - p.s) >= clearance);
      CHECK(std::fabs(track_progress(tr->view(), 0.f, p.s)) >= clearance);
      for (size_t j = 0; j < i; j += 3) CHECK(std::hypot(a[i] - a[j], a[i + 1] - a[j + 1]) >= spacing);
    }
    CHECK(random_obstacles(*tr, 10, 0.1f, 42, spacing, clearance, margin) == a);
    CHECK(random_obstacles(*tr, 10, 0.1f, 43, spacing, clearance, margin) != a);
  }
  // For a centred centreline the margin is |e| <= h - lateral_margin.
  const auto c = random_obstacles(t, 10, 0.1f, 5, 0.3f, 1.0f, 0.1f);
  for (size_t i = 0; i < c.size(); i += 3) CHECK(std::fabs(t.exact(c[i], c[i + 1]).e) <= 0.2478f - 0.1f + 1e-4f);
  CHECK(random_obstacles(t, 0, 0.1f, 1, 0.3f, 1.0f, 0.0f).empty());
  CHECK_THROWS_AS(random_obstacles(t, 200, 0.1f, 1, 0.6f, 1.0f, 0.0f), ConfigError);
  CHECK_THROWS_AS(random_obstacles(t, 1, 0.1f, 1, 0.3f, 7.0f, 0.0f), ConfigError);
}

TEST_CASE("track files: errors name file:line:column and say what to do") {
  std::string f;
  std::string m = load_error("unknown.toml", "[track]\ntiles = \"urdl\"\nwal_m = 0.05\n", &f);
  CHECK(at_line(m, f, 3));
  CHECK(m.find("wal_m") != std::string::npos);
  CHECK(m.find("wall_m") != std::string::npos);  // did you mean

  m = load_error("badmove.toml", "[track]\n\ntiles = \"urdx\"\n", &f);
  CHECK(at_line(m, f, 3));
  CHECK(m.find("move 4") != std::string::npos);

  m = load_error("open.toml", "[track]\ntiles = \"uurd\"\n", &f);
  CHECK(at_line(m, f, 2));
  CHECK(m.find("do not close") != std::string::npos);

  m = load_error("cross.toml", "[track]\ntiles = \"urdlurdl\"\n", &f);
  CHECK(at_line(m, f, 2));
  CHECK(m.find("second time") != std::string::npos);

  m = load_error("start.toml", "[track]\ntiles = \"urdl\"\nstart_tile = [5, 5]\n", &f);
  CHECK(at_line(m, f, 3));
  CHECK(m.find("not one of the track's tiles") != std::string::npos);

  m = load_error("radius.toml", "[track]\ntiles = \"urdl\"\ncorner_radius_m = 0.5\n", &f);
  CHECK(at_line(m, f, 3));

  m = load_error("rows.toml", "[track]\nhalf_width_m = 0.3\ncentreline = [[0, 0, 1], [1, 0, 1], [1, 1, 1]]\n", &f);
  CHECK(at_line(m, f, 3));
  CHECK(m.find("[[x, y], ...]") != std::string::npos);

  m = load_error("hwcount.toml",
                 "[track]\ncentreline = [[0, 0], [1, 0], [1, 1], [0, 1]]\nhalf_width_m = [0.2, 0.2]\n", &f);
  CHECK(at_line(m, f, 3));
  CHECK(m.find("2 values for 4") != std::string::npos);

  m = load_error("mixed.toml",
                 "[track]\ncentreline = [[0, 0], [1, 0], [1, 1], [0, 1]]\nhalf_width_m = 0.2\nwall_m = 0.05\n", &f);
  CHECK(at_line(m, f, 4));
  CHECK(m.find("tile form") != std::string::npos);

  m = load_error("both.toml", "[track]\ncentreline = [[0, 0], [1, 0], [1, 1]]\ntiles = \"urdl\"\n", &f);
  CHECK(at_line(m, f, 3));

  m = load_error("nohw.toml", "[track]\ncentreline = [[0, 0], [1, 0], [1, 1]]\n", &f);
  CHECK(m.find("half_width_m") != std::string::npos);

  m = load_error("syntax.toml", "[track]\ntiles = \"urdl\nx = 1\n", &f);
  CHECK(at_line(m, f, 2));

  m = load_error("racing.toml", "[track]\ntiles = \"urdl\"\n[track.racing_line]\nsmoothing = 0.3\n", &f);
  CHECK(at_line(m, f, 4));
  CHECK(m.find("smoothing_m") != std::string::npos);

  m = load_error("notrack.toml", "[trak]\ntiles = \"urdl\"\n", &f);
  CHECK(m.find("[track]") != std::string::npos);

  const auto missing = std::filesystem::temp_directory_path() / "ramppi_test_track" / "missing.toml";
  try {
    load_track(missing);
    FAIL("no error for a missing file");
  } catch (const ConfigError& e) {
    CHECK(std::string(e.what()).rfind(missing.string(), 0) == 0);
  }

  // And a good minimal centreline file loads, with a repeated end point dropped.
  CHECK(load_error("ok.toml",
                   "[track]\ncentreline = [[0, 0], [2, 0], [2, 2], [0, 2], [0, 0]]\n"
                   "half_width_m = 0.2\ninterpolation = \"linear\"\n") == "");
  const Track sq = load_track(write_temp("ok.toml",
                                         "[track]\ncentreline = [[0, 0], [2, 0], [2, 2], [0, 2], [0, 0]]\n"
                                         "half_width_m = 0.2\ninterpolation = \"linear\"\n"));
  CHECK(sq.length == doctest::Approx(8.0).epsilon(1e-5));
  CHECK(sq.name == "ok");
}

TEST_CASE("tile options: start point, origin") {
  TileTrackOptions o = paper_options();
  o.has_start_xy = true;
  o.start_x = 2.22f;
  o.start_y = 1.8f;
  const Track a = make_tile_track(kPaperMoves, o);
  CHECK(a.pose_at(0.f).x == doctest::Approx(2.1).epsilon(1e-4));
  CHECK(a.pose_at(0.f).y == doctest::Approx(1.8).epsilon(1e-3));
  TileTrackOptions b = paper_options();
  b.origin_x = 1.f;
  b.origin_y = -2.f;
  const Track c = make_tile_track(kPaperMoves, b);
  CHECK(c.pose_at(0.f).x == doctest::Approx(3.1).epsilon(1e-5));
  CHECK(c.pose_at(0.f).y == doctest::Approx(-0.2).epsilon(1e-4));
  CHECK_THROWS_AS(make_tile_track("urd", TileTrackOptions{}), ConfigError);
  CHECK_THROWS_AS(make_tile_track("udud", TileTrackOptions{}), ConfigError);
}
