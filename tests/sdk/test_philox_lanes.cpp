// The SIMD-lane Philox (philox_lanes.hpp) and the noise plugins' batch entry point that uses it
// give the same bits as one RngStream at a time.
#include <doctest/doctest.h>

#include <cstring>
#include <random>
#include <vector>

#include "ramppi/sdk/noise_plugin.hpp"
#include "ramppi/sdk/philox.hpp"
#include "ramppi/sdk/philox_lanes.hpp"

TEST_CASE("philox_lanes equals philox4x32_10 lane by lane") {
  std::mt19937 gen(7);
  ramppi::PhiloxLanes L;
  for (int n : {1, 3, 8, 17, 64}) {
    const uint32_t k0 = gen(), k1 = gen();
    for (int i = 0; i < n; ++i)
      for (int w = 0; w < 4; ++w) L.c[w][i] = gen();
    ramppi::philox_lanes(L, n, k0, k1);
    for (int i = 0; i < n; ++i) {
      const auto r = ramppi::philox4x32_10(
          ramppi::Philox4x32{{L.c[0][i], L.c[1][i], L.c[2][i], L.c[3][i]}}, k0, k1);
      for (int w = 0; w < 4; ++w) REQUIRE(L.out[w][i] == r.v[w]);
    }
  }
}

namespace {
// Draws dim normals, then `extra` uniforms: more words than the blocks computed ahead.
struct DrawMath {
  struct Params {
    int extra = 0;
  };
  static void sample(const Params& p, ramppi::RngStream& rng, int dim, float* w) {
    for (int i = 0; i < dim; ++i) w[i] = rng.normal();
    for (int i = 0; i < p.extra && dim > 0; ++i) w[i % dim] += rng.uniform();
  }
};
}  // namespace

TEST_CASE("noise_sample with blocks computed in lanes equals one stream at a time") {
  for (int dim : {1, 2, 3, 4, 5, 6, 8, 9, 16})
    for (int count : {1, 5, 64, 65, 300})
      for (int extra : {0, 7}) {
        DrawMath::Params p;
        p.extra = extra;
        std::vector<float> got(static_cast<size_t>(dim) * count), want(got.size());
        ramppi::detail::noise_sample<DrawMath>(&p, dim, count, 0x1234567890ull, 2, 9, 41, 3, 17,
                                               got.data());
        for (int i = 0; i < count; ++i) {
          ramppi::RngStream rng(0x1234567890ull, 2, 9, 41, 3 + i, 17);
          DrawMath::sample(p, rng, dim, want.data() + static_cast<size_t>(i) * dim);
        }
        REQUIRE(std::memcmp(got.data(), want.data(), got.size() * sizeof(float)) == 0);
      }
}
