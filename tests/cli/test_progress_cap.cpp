// The progress plugin's cap against jumps through walls (max_speed_mps), on the oval track.
#include <doctest/doctest.h>

#include <ramppi/plugin_host.hpp>
#include <ramppi/sim/track.hpp>

#include <vector>

namespace {

float progress_cost(const ramppi::PluginInstance& c, const ramppi::CostContext& ctx,
                    const ramppi::Track::Pose& p, int k) {
  std::vector<float> x(ctx.state_dim, 0.f);
  x[0] = p.x;
  x[1] = p.y;
  float out = 0.f;
  c.descriptor().cost->accumulate(c.params(), &ctx, 1, x.data(), nullptr, 0, k, 1.f, &out);
  return out;
}

}  // namespace

TEST_CASE("progress: max_speed_mps caps the progress a trajectory can claim") {
  const ramppi::Track track = ramppi::load_track(RAMPPI_SOURCE_DIR "/configs/tracks/oval.toml");
  ramppi::CostContext ctx{};
  ctx.world.track = track.view();
  ctx.world.obstacles = nullptr;
  ctx.world.n_obstacles = 0;
  ctx.state_dim = 3;
  ctx.dt = 0.02f;
  const auto start = track.pose_at(1.0f);
  ctx.x0[0] = start.x;
  ctx.x0[1] = start.y;
  ramppi::PluginHost host;
  auto paper = host.instantiate("progress", ramppi::PluginKind::Cost, "c4 = 0.6\nc5 = 2.0");
  auto capped = host.instantiate("progress", ramppi::PluginKind::Cost,
                                 "c4 = 0.6\nc5 = 2.0\nmax_speed_mps = 4.0");
  // K = 30 steps of 0.02 s at 4 m/s: a 2.4 m cap.
  const auto near = track.pose_at(1.0f + 1.5f), far = track.pose_at(1.0f + 3.0f),
             back = track.pose_at(1.0f - 3.0f);
  CHECK(progress_cost(paper, ctx, near, 30) == doctest::Approx(0.6 - 2.0 * 1.5).epsilon(1e-2));
  CHECK(progress_cost(capped, ctx, near, 30) == doctest::Approx(0.6 - 2.0 * 1.5).epsilon(1e-2));
  // 3 m in 0.6 s is a jump: no progress at all (not the cap), so it is never worth it.
  CHECK(progress_cost(paper, ctx, far, 30) == doctest::Approx(0.6 - 2.0 * 3.0).epsilon(1e-2));
  CHECK(progress_cost(capped, ctx, far, 30) == doctest::Approx(0.6));
  CHECK(progress_cost(capped, ctx, back, 30) == doctest::Approx(0.6));
  // The cap grows with the step index: 3 m is plausible over 50 steps (4 m).
  CHECK(progress_cost(capped, ctx, far, 50) == doctest::Approx(0.6 - 2.0 * 3.0).epsilon(1e-2));
}
