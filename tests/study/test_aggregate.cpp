// The study table and aggregate.csv from a results.csv written by hand: pooled counts with
// their exact intervals, the ratio with its significance, lap times bootstrapped over laps.
#include <doctest/doctest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "ramppi/study/bootstrap.hpp"
#include "ramppi/study/intervals.hpp"
#include "ramppi/study/study.hpp"

namespace fs = std::filesystem;
using namespace ramppi;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("ramppi-test-aggregate-" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// aggregate.csv as rows of column -> value (its fields hold no commas here).
std::vector<std::map<std::string, std::string>> read_aggregate(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> head;
  std::vector<std::map<std::string, std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (!line.empty() && line.back() == ',') f.push_back("");
    if (head.empty()) {
      head = f;
      continue;
    }
    std::map<std::string, std::string> r;
    for (size_t i = 0; i < head.size() && i < f.size(); ++i) r[head[i]] = f[i];
    rows.push_back(r);
  }
  return rows;
}

double at(const std::map<std::string, std::string>& r, const std::string& k) {
  REQUIRE(r.count(k));
  return std::stod(r.at(k));
}

// The 2-seed case: RA-MPPI 1 and 4 events in 3 + 3 laps (a mean over seeds of 0.833
// +- 6.353 with Student's t, down to -5.5); MPPI 12 and 12 in 3 and 2 + 1 invalid laps.
const char* kResults =
    "id,controller,seed,risk,laps,invalid_laps,lap_time_mean_s,lap_times_s,"
    "collision_time_per_lap_s,scored_distance_laps,scored_obstacle_collisions,"
    "scored_boundary_violations,iteration_ms_median,failed\n"
    "ra_s1,ra_mppi,1,true,3,0,8.0,7.9 8.0 8.1,0.05,3.2,1,0,50,false\n"
    "ra_s2,ra_mppi,2,true,3,0,8.1,8.0 8.1 8.2,0.10,3.1,3,1,52,false\n"
    "mppi_s1,mppi,1,false,3,0,7.5,7.4 7.5 7.6,0.40,3.0,9,3,40,false\n"
    "mppi_s2,mppi,2,false,2,1,7.6,7.5 7.7,0.50,3.4,10,2,41,true\n";

}  // namespace

TEST_CASE("study table: pooled events with exact intervals, never below zero, significance") {
  const fs::path d = scratch("pooled");
  std::ofstream(d / "results.csv") << kResults;
  const std::string table = study_table(d);
  INFO(table);
  const auto rows = read_aggregate(d / "aggregate.csv");
  REQUIRE(rows.size() == 2);
  const auto& ra = rows[0];
  const auto& mppi = rows[1];
  CHECK(ra.at("risk") == "true");
  CHECK(at(ra, "scored_laps") == 6);
  CHECK(at(ra, "collision_events") == 5);
  CHECK(at(mppi, "scored_laps") == 6);
  CHECK(at(mppi, "collision_events") == 24);
  CHECK(at(mppi, "failed") == 1);
  // 5 events in 6 laps: Garwood [1.6235, 11.6683] / 6.
  CHECK(at(ra, "collisions_per_lap") == doctest::Approx(5.0 / 6).epsilon(1e-3));
  CHECK(at(ra, "collisions_per_lap_lo") == doctest::Approx(1.6235 / 6).epsilon(1e-3));
  CHECK(at(ra, "collisions_per_lap_hi") == doctest::Approx(11.6683 / 6).epsilon(1e-3));
  for (const auto& r : rows)
    for (const char* k : {"collisions_per_lap_lo", "obstacle_per_lap_lo", "boundary_per_lap_lo",
                          "collisions_per_lap_distance_lo", "lap_time_mean_s_lo"})
      CHECK(at(r, k) >= 0);
  // The ratio: 5 of 29 events; the same as rate_ratio_interval, and significant (below 1).
  const Interval expect = rate_ratio_interval(5, 6.0, 24, 6.0);
  CHECK(at(ra, "collision_ratio") == doctest::Approx(5.0 / 24).epsilon(1e-3));
  CHECK(at(ra, "collision_ratio_lo") == doctest::Approx(expect.lo).epsilon(1e-3));
  CHECK(at(ra, "collision_ratio_hi") == doctest::Approx(expect.hi).epsilon(1e-3));
  CHECK(expect.hi < 1);
  CHECK(ra.at("collision_ratio_significant") == "true");
  // Per distance: 5 events over 6.3 track lengths against 24 over 6.4.
  CHECK(at(ra, "collisions_per_lap_distance") == doctest::Approx(5 / 6.3).epsilon(1e-3));
  CHECK(at(ra, "collision_distance_ratio") ==
        doctest::Approx((5 / 6.3) / (24 / 6.4)).epsilon(1e-3));
  // Lap times: the pooled mean of the valid laps, bootstrapped as bootstrap.hpp does.
  const Strata ra_laps = {{7.9, 8.0, 8.1}, {8.0, 8.1, 8.2}},
               mppi_laps = {{7.4, 7.5, 7.6}, {7.5, 7.7}};
  const Interval lap = bootstrap_mean_interval(ra_laps);
  CHECK(at(ra, "valid_laps") == 6);
  CHECK(at(mppi, "valid_laps") == 5);
  CHECK(at(ra, "lap_time_mean_s") == doctest::Approx(8.05).epsilon(1e-4));
  CHECK(at(ra, "lap_time_mean_s_lo") == doctest::Approx(lap.lo).epsilon(1e-4));
  CHECK(at(ra, "lap_time_mean_s_hi") == doctest::Approx(lap.hi).epsilon(1e-4));
  CHECK(at(ra, "lap_time_ratio") == doctest::Approx(8.05 / 7.54).epsilon(1e-4));
  CHECK(ra.at("lap_time_ratio_significant") == "true");
  CHECK(mppi.at("collision_ratio") == "");  // the baseline has no ratio
  // The table says the same, with the counts it rests on.
  CHECK(table.find("0.833 [0.271, 1.945]") != std::string::npos);
  CHECK(table.find("events") != std::string::npos);
  CHECK(table.find("+-") == std::string::npos);
  // Deterministic: aggregating again writes the same aggregate.csv.
  std::ifstream first(d / "aggregate.csv");
  const std::string before((std::istreambuf_iterator<char>(first)),
                           std::istreambuf_iterator<char>());
  (void)study_table(d);
  std::ifstream second(d / "aggregate.csv");
  const std::string after((std::istreambuf_iterator<char>(second)),
                          std::istreambuf_iterator<char>());
  CHECK(before == after);
}

TEST_CASE("study table: zero events, and a results.csv without lap times") {
  const fs::path d = scratch("zero");
  // RA-MPPI without a collision in 20 laps, MPPI 6 in 20; no lap_times_s column (older file).
  std::ofstream(d / "results.csv")
      << "id,controller,seed,risk,laps,invalid_laps,lap_time_mean_s,collision_time_per_lap_s,"
         "scored_distance_laps,scored_obstacle_collisions,scored_boundary_violations,"
         "iteration_ms_median,failed\n"
         "ra_s1,ra_mppi,1,true,20,0,8.0,0,20.1,0,0,50,false\n"
         "mppi_s1,mppi,1,false,20,0,7.0,0.2,20.0,6,0,40,false\n";
  const std::string table = study_table(d);
  INFO(table);
  const auto rows = read_aggregate(d / "aggregate.csv");
  REQUIRE(rows.size() == 2);
  CHECK(at(rows[0], "collisions_per_lap") == 0);
  CHECK(at(rows[0], "collisions_per_lap_lo") == 0);
  CHECK(at(rows[0], "collisions_per_lap_hi") == doctest::Approx(3.6889 / 20).epsilon(1e-3));
  CHECK(at(rows[0], "collision_ratio") == 0);
  CHECK(at(rows[0], "collision_ratio_lo") == 0);
  CHECK(std::isfinite(at(rows[0], "collision_ratio_hi")));
  CHECK(rows[0].at("collision_ratio_significant") == "true");  // 0 of 6: p_hi = 0.4593 < 0.5
  CHECK(at(rows[0], "lap_time_mean_s") == doctest::Approx(8.0));
  CHECK(rows[0].at("lap_time_mean_s_lo") == "nan");
  CHECK(table.find("no lap_times_s column") != std::string::npos);
}

TEST_CASE("study table: a results.csv that lacks a needed column is refused with its names") {
  const fs::path d = scratch("columns");
  std::ofstream(d / "results.csv") << "id,seed,risk,laps\nx,1,true,3\n";
  CHECK_THROWS_WITH(study_table(d), doctest::Contains("scored_obstacle_collisions"));
}
