// Philox4x32-10 against Random123 (an independent implementation) and its known answers.
#include <Random123/philox.h>
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "ramppi/sdk/philox.hpp"

TEST_CASE("philox4x32-10 matches Random123's known-answer vector for counter 0, key 0") {
  ramppi::Philox4x32 c{{0, 0, 0, 0}};
  const auto r = ramppi::philox4x32_10(c, 0, 0);
  CHECK(r.v[0] == 0x6627e8d5u);
  CHECK(r.v[1] == 0xe169c58du);
  CHECK(r.v[2] == 0xbc57ac4cu);
  CHECK(r.v[3] == 0x9b00dbd8u);
}

TEST_CASE("philox4x32-10 matches Random123 on random counters and keys") {
  std::mt19937_64 gen(12345);
  r123::Philox4x32 ref;
  for (int i = 0; i < 1000; ++i) {
    r123::Philox4x32::ctr_type c = {{static_cast<uint32_t>(gen()), static_cast<uint32_t>(gen()),
                                     static_cast<uint32_t>(gen()), static_cast<uint32_t>(gen())}};
    r123::Philox4x32::key_type k = {{static_cast<uint32_t>(gen()), static_cast<uint32_t>(gen())}};
    const auto expect = ref(c, k);
    const auto got = ramppi::philox4x32_10(ramppi::Philox4x32{{c[0], c[1], c[2], c[3]}}, k[0], k[1]);
    for (int j = 0; j < 4; ++j) REQUIRE(got.v[j] == expect[j]);
  }
}

TEST_CASE("a stream is a pure function of (seed, purpose, iteration, sample, rollout, step)") {
  ramppi::RngStream a(7, ramppi::kRngDisturbance, 3, 11, 5, 2);
  ramppi::RngStream b(7, ramppi::kRngDisturbance, 3, 11, 5, 2);
  for (int i = 0; i < 100; ++i) CHECK(a.next_u32() == b.next_u32());
  // Changing any index changes the numbers.
  const unsigned base = ramppi::RngStream(7, ramppi::kRngDisturbance, 3, 11, 5, 2).next_u32();
  CHECK(ramppi::RngStream(8, ramppi::kRngDisturbance, 3, 11, 5, 2).next_u32() != base);
  CHECK(ramppi::RngStream(7, ramppi::kRngExploration, 3, 11, 5, 2).next_u32() != base);
  CHECK(ramppi::RngStream(7, ramppi::kRngDisturbance, 4, 11, 5, 2).next_u32() != base);
  CHECK(ramppi::RngStream(7, ramppi::kRngDisturbance, 3, 12, 5, 2).next_u32() != base);
  CHECK(ramppi::RngStream(7, ramppi::kRngDisturbance, 3, 11, 6, 2).next_u32() != base);
  CHECK(ramppi::RngStream(7, ramppi::kRngDisturbance, 3, 11, 5, 3).next_u32() != base);
}

TEST_CASE("uniform() lies in (0, 1) and normal() has mean 0 and variance 1 (fixed seed, 5 sigma)") {
  ramppi::RngStream r(1, ramppi::kRngPlant, 0, 0, 0, 0);
  const int n = 200000;  // within one step's 1024-word budget? no: use fresh streams per batch
  double sum = 0, sum2 = 0, umin = 1, umax = 0;
  for (int i = 0; i < n; ++i) {
    ramppi::RngStream s(1, ramppi::kRngPlant, 0, static_cast<unsigned>(i), 0, 0);
    const float u = s.uniform();
    umin = std::min<double>(umin, u);
    umax = std::max<double>(umax, u);
    const float z = s.normal();
    sum += z;
    sum2 += z * z;
  }
  CHECK(umin > 0.0);
  CHECK(umax < 1.0);
  const double mean = sum / n, var = sum2 / n - mean * mean;
  // Standard errors: mean 1/sqrt(n) = 0.0022, variance sqrt(2/n) = 0.0032.
  CHECK(std::abs(mean) < 5 * 0.0023);
  CHECK(std::abs(var - 1.0) < 5 * 0.0032);
}
