// The fused kernels' block forms of the random draws (framework/src/lane_random.hpp) against its
// one-step forms, bit for bit: the normals of several steps drawn together (lane_steps_normals,
// lane_philox4) and a stream whose first blocks were computed ahead (lane_first_blocks4,
// RngStream::ahead), with draws beyond those blocks and masked draws before and after them; and
// gather_run (lane_types.hpp: a run of consecutive floats per lane) against its scalar form. The
// one-step forms are checked against the scalar RngStream through the fused kernels
// (test_cpu_fused.cpp); here the lanes are those of this test's build (8 without AVX-512).
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <vector>

// In the order of the generated kernel source:
// clang-format off
#include "ramppi/sdk/hd.hpp"
#include "lane_types.hpp"
#include "lane_random.hpp"
// clang-format on

namespace {

using ramppi::LaneF;
using ramppi::LaneVu;

bool same(const LaneF& a, const LaneF& b) { return std::memcmp(&a.v, &b.v, sizeof a.v) == 0; }
bool same(const LaneVu& a, const LaneVu& b) { return std::memcmp(&a, &b, sizeof a) == 0; }
// The lanes where m holds (a masked draw's other lanes are unspecified: they must not be used).
bool same_where(const ramppi::LaneM& m, const LaneF& a, const LaneF& b) {
  for (int l = 0; l < ramppi::kLanes; ++l)
    if (m.v[l] != 0 && std::memcmp(&a.v[0] + l, &b.v[0] + l, sizeof(float)) != 0) return false;
  return true;
}

// Per-lane sample and rollout indices that differ in every lane.
void indices(LaneVu& sample, LaneVu& rollout) {
  for (int l = 0; l < ramppi::kLanes; ++l) {
    sample[l] = 100u + 3u * static_cast<unsigned>(l);
    rollout[l] = 7u * static_cast<unsigned>(l);
  }
}

}  // namespace

TEST_CASE("lane_steps_normals draws each step's normals as lane_step_normals does") {
  unsigned k0, k1;
  ramppi::lane_stream_key(0x1234567890ABCDEFull, 1u, k0, k1);
  LaneVu sample, rollout;
  indices(sample, rollout);
  for (int dim = 1; dim <= 6; ++dim)
    for (int nsteps = 1; nsteps <= 11; ++nsteps) {
      CAPTURE(dim);
      CAPTURE(nsteps);
      const int stride = dim + 1;  // a stride other than dim
      std::vector<LaneF> z(static_cast<size_t>(nsteps * stride), LaneF(0.f));
      ramppi::lane_steps_normals(k0, k1, 9u, sample, rollout, 13u, nsteps, dim, z.data(), stride);
      for (int q = 0; q < nsteps; ++q) {
        LaneF ref[8];
        ramppi::lane_step_normals(k0, k1, 9u, sample, rollout, 13u + q, dim, ref);
        for (int j = 0; j < dim; ++j) CHECK(same(z[q * stride + j], ref[j]));
      }
    }
}

// Two lane streams of (kSeed, kRngDisturbance, iteration 5, the lanes' samples and rollouts,
// step 20 + q): plain(q) computes its blocks as it draws, pre(q) takes its first two from the
// blocks that lane_first_blocks4 computed for steps 20 .. 23.
struct AheadStreams {
  static constexpr unsigned long long kSeed = 0xFEEDFACE12345ull;
  LaneVu sample, rollout;
  LaneVu ahead[4][2][4];
  AheadStreams() {
    indices(sample, rollout);
    unsigned k0, k1;
    ramppi::lane_stream_key(kSeed, 2u, k0, k1);
    ramppi::lane_first_blocks4<2>(k0, k1, 5u, sample, rollout, 20u, ahead);
  }
  ramppi::RngStream plain(int q) const {
    return ramppi::RngStream(kSeed, 2u, 5u, sample, rollout, 20u + static_cast<unsigned>(q));
  }
  ramppi::RngStream pre(int q) const {
    ramppi::RngStream s = plain(q);
    s.ahead = ahead[q];
    s.n_ahead = 2;
    return s;
  }
};

ramppi::LaneM lanes_where(bool (*holds)(int)) {
  ramppi::LaneM m;
  for (int l = 0; l < ramppi::kLanes; ++l) m.v[l] = holds(l) ? -1 : 0;
  return m;
}

TEST_CASE("a lane stream with its first blocks computed ahead draws the same words") {
  const AheadStreams streams;
  const ramppi::LaneM even = lanes_where([](int l) { return l % 2 == 0; });
  const ramppi::LaneM first_half = lanes_where([](int l) { return l < ramppi::kLanes / 2; });
  SUBCASE("three normals (6 words), words into the third block, masked draws, more words") {
    for (int q = 0; q < 4; ++q)
      for (const bool masked : {false, true}) {
        CAPTURE(q);
        CAPTURE(masked);
        ramppi::RngStream plain = streams.plain(q), pre = streams.pre(q);
        for (int i = 0; i < 3; ++i) CHECK(same(plain.normal(), pre.normal()));
        for (int i = 0; i < 5; ++i) CHECK(same(plain.next_u32(), pre.next_u32()));
        if (masked) {  // the stream's per-lane positions from here on
          CHECK(same_where(even, plain.normal(even), pre.normal(even)));
          CHECK(same_where(even, plain.uniform(even), pre.uniform(even)));
        }
        for (int i = 0; i < 6; ++i) CHECK(same(plain.uniform(), pre.uniform()));
      }
  }
  SUBCASE("a masked draw first: the lanes' positions part before any block is taken") {
    for (int q = 0; q < 4; ++q) {
      CAPTURE(q);
      ramppi::RngStream plain = streams.plain(q), pre = streams.pre(q);
      for (int i = 0; i < 4; ++i)
        CHECK(same_where(first_half, plain.normal(first_half), pre.normal(first_half)));
      for (int i = 0; i < 9; ++i) CHECK(same(plain.next_u32(), pre.next_u32()));
    }
  }
}

// gather_run's lane form against its scalar form and the table, for a run of N floats per lane,
// one run ending at the table's last element (under ASan a read beyond it is an error).
template <int N>
void check_gather_run(const std::vector<float>& table) {
  CAPTURE(N);
  const int size = static_cast<int>(table.size());
  ramppi::LaneI i;
  for (int l = 0; l < ramppi::kLanes; ++l) i.v[l] = (7 * l) % (size - N + 1);
  i.v[ramppi::kLanes - 1] = size - N;
  LaneF v[N];
  ramppi::gather_run<N>(table.data(), i, v);
  for (int l = 0; l < ramppi::kLanes; ++l) {
    float ref[N];
    ramppi::gather_run<N>(table.data(), static_cast<int>(i.v[l]), ref);
    for (int j = 0; j < N; ++j) {
      CHECK(ref[j] == table[static_cast<size_t>(i.v[l] + j)]);
      CHECK(v[j][l] == ref[j]);
    }
  }
}

TEST_CASE("gather_run reads each lane's run of floats, and nothing past it") {
  // This build's lanes are the generic form; the AVX2 and AVX-512 forms run in the fused
  // kernels' track queries (test_cpu_fused.cpp against the scalar path, 8 against 16 lanes).
  std::vector<float> table(64);
  for (size_t k = 0; k < table.size(); ++k) table[k] = 0.5f * static_cast<float>(k) - 7.f;
  check_gather_run<1>(table);
  check_gather_run<2>(table);
  check_gather_run<3>(table);
  check_gather_run<5>(table);
  check_gather_run<6>(table);
  check_gather_run<8>(table);
}
