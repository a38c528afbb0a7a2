// `ramppi track generate` / `ramppi track check`, and a study over generated tracks: each
// point's run leaves the track it drove in points/<id>/track.toml, the same bytes as
// `ramppi track generate` of that seed.
#include <doctest/doctest.h>
#include <fmt/format.h>

#include <string>

#include "study_test_util.hpp"

using namespace study_test;

TEST_CASE(
    "ramppi track generate: a track file that loads, the same bytes for the same seed, errors located") {
  const fs::path d = scratch("track_generate");
  const std::string a = (d / "a.toml").string(), b = (d / "b.toml").string(),
                    c = (d / "c.toml").string();
  Result r = sh(fmt::format("{} track generate --seed 4 --out {}", RAMPPI_CLI, a));
  INFO(r.out);
  CHECK(r.code == 0);
  CHECK(r.out.find("tiles") != std::string::npos);
  CHECK(sh(fmt::format("{} track generate --seed 4 --out {}", RAMPPI_CLI, b)).code == 0);
  CHECK(slurp(a) == slurp(b));
  CHECK(sh(fmt::format("{} track generate --seed 5 --out {}", RAMPPI_CLI, c)).code == 0);
  CHECK(slurp(a) != slurp(c));
  r = sh(fmt::format("{} track check {}", RAMPPI_CLI, a));
  CHECK(r.code == 0);
  CHECK(r.out.find("start line at (2.1") != std::string::npos);  // racing line: x near 2.1 +- 0.2
  r = sh(fmt::format("{} track generate --seed 4 --set tiles_min=3 --out {}", RAMPPI_CLI, a));
  CHECK(r.code == 2);
  CHECK(r.out.find("world.track.generated.tiles_min = 3: must be in [4, 400]") !=
        std::string::npos);
  r = sh(fmt::format("{} track generate --set tile_size=1 --out {}", RAMPPI_CLI, a));
  CHECK(r.code == 2);
  CHECK(r.out.find("tile_size") != std::string::npos);
  fs::remove_all(d);
}

TEST_CASE(
    "ramppi study over world.track.generated.seed: points/<id>/track.toml is the generated track") {
  const fs::path d = scratch("track_study");
  std::string base = oval_base(1.0);
  const std::string start = "initial_state = [1.5, 0.0, 1.5708]";
  base.replace(base.find(start), start.size(), "initial_state = [2.22, 1.8, -1.5708]");
  spit(d / "base.toml", base);
  spit(d / "study.toml", R"([study]
base = "base.toml"
seeds = [1]
workers = 2
[set]
"world.track" = { generated = { seed = 1, racing_line = false } }
[grid]
"world.track.generated.seed" = [3, 8]
)");
  const Result r = sh(fmt::format("{} study {} --out {} --quiet --no-plot", RAMPPI_CLI,
                                  (d / "study.toml").string(), (d / "out").string()));
  INFO(r.out);
  REQUIRE(r.code == 0);
  const std::string header = slurp(d / "out" / "results.csv").substr(0, 40);
  CHECK(header.find("id,world.track.generated.seed,seed") == 0);
  for (int seed : {3, 8}) {
    CAPTURE(seed);
    const fs::path point = d / "out" / "points" / fmt::format("generated.seed-{}_seed-1", seed);
    REQUIRE(fs::exists(point / "track.toml"));
    const fs::path mine = d / fmt::format("gen{}.toml", seed);
    CHECK(sh(fmt::format("{} track generate --seed {} --set racing_line=false --out {}", RAMPPI_CLI,
                         seed, mine.string()))
              .code == 0);
    CHECK(slurp(point / "track.toml") == slurp(mine));
    CHECK(sh(fmt::format("{} track check {}", RAMPPI_CLI, (point / "track.toml").string())).code ==
          0);
  }
  fs::remove_all(d);
}
