// Philox4x32-10 and the SDK's uniform / normal draws for kLanes streams at once, one per SIMD lane,
// for the CPU backend's fused kernels (pasted into their source after lane_types.hpp). The
// random bits are philox.hpp's exactly (integer operations); normal() uses lane_types.hpp's
// logf and sincos_pi, so normals agree with the scalar RngStream::normal() to a few ulp.
#pragma once

namespace ramppi {

typedef unsigned LaneVu __attribute__((vector_size(4 * kLanes)));
typedef unsigned long long LaneVu64 __attribute__((vector_size(8 * kLanes)));

// hi, lo of a * b for each lane.
inline void lane_mulhilo(unsigned a, LaneVu b, LaneVu& hi, LaneVu& lo) {
#if defined(__AVX512F__)
  // As below, in one zmm register; the even lanes' high words are swapped down into the odd
  // products by one masked shuffle (where AVX2 needs a shift and a blend).
  const __m512i bb = reinterpret_cast<__m512i>(b), aa = _mm512_set1_epi32(static_cast<int>(a));
  const __m512i even = _mm512_mul_epu32(bb, aa);
  const __m512i odd = _mm512_mul_epu32(_mm512_srli_epi64(bb, 32), aa);
  hi = reinterpret_cast<LaneVu>(_mm512_mask_shuffle_epi32(odd, 0x5555, even, _MM_PERM_CDAB));
#elif defined(__AVX2__)
  // 32 x 32 -> 64 products of the even lanes and of the odd lanes (moved down), then the high
  // words of both interleaved back.
  const __m256i bb = reinterpret_cast<__m256i>(b), aa = _mm256_set1_epi32(static_cast<int>(a));
  const __m256i even = _mm256_mul_epu32(bb, aa);
  const __m256i odd = _mm256_mul_epu32(_mm256_srli_epi64(bb, 32), aa);
  hi = reinterpret_cast<LaneVu>(_mm256_blend_epi32(_mm256_srli_epi64(even, 32), odd, 0xAA));
#else
  const LaneVu64 p = __builtin_convertvector(b, LaneVu64) * static_cast<unsigned long long>(a);
  hi = __builtin_convertvector(p >> 32, LaneVu);
#endif
  lo = b * a;
}

// One Philox4x32-10 block per lane (philox4x32_10).
inline void lane_philox(LaneVu c[4], unsigned k0, unsigned k1) {
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k0 += 0x9E3779B9u;
      k1 += 0xBB67AE85u;
    }
    LaneVu hi0, lo0, hi1, lo1;
    lane_mulhilo(0xD2511F53u, c[0], hi0, lo0);
    lane_mulhilo(0xCD9E8D57u, c[2], hi1, lo1);
    const LaneVu n0 = hi1 ^ c[1] ^ k0, n2 = hi0 ^ c[3] ^ k1;
    c[0] = n0;
    c[1] = lo1;
    c[2] = n2;
    c[3] = lo0;
  }
}

// RngStream::uniform() of one word per lane.
inline LaneF lane_uniform(LaneVu w) {
  const LaneVf f = __builtin_convertvector(reinterpret_cast<LaneVi>(w >> 8), LaneVf);
  return (LaneF(f) + 0.5f) * (1.0f / 16777216.0f);
}

// RngStream::normal()'s Box-Muller pair from two words: r cos t (the first draw), r sin t (the
// spare).
inline void lane_box_muller(LaneVu w1, LaneVu w2, LaneF* first, LaneF* second) {
  const LaneF u1 = lane_uniform(w1), u2 = lane_uniform(w2);
  const LaneF r = sqrtf(-2.0f * logf(u1));
  LaneF st, ct;
  sincos_pi(2.0f * u2, &st, &ct);  // as philox.hpp: the angle 2 pi u2 in half-turns
  *first = r * ct;
  *second = r * st;
}

// philox.hpp's stream key.
inline void lane_stream_key(unsigned long long seed, unsigned purpose, unsigned& k0, unsigned& k1) {
  k0 = static_cast<unsigned>(seed);
  k1 = static_cast<unsigned>(seed >> 32) ^ (purpose * 0x85EBCA6Bu);
}

// The normals z[0..dim) of step `step` of 8 streams (seed, purpose, iteration, sample, rollout)
// whose sample (or rollout) index differs per lane: RngStream(...).normal() dim times.
inline void lane_step_normals(unsigned k0, unsigned k1, unsigned iteration, LaneVu sample,
                              LaneVu rollout, unsigned step, int dim, LaneF* z) {
  for (int b = 0; 4 * b < 2 * ((dim + 1) / 2); ++b) {
    LaneVu c[4] = {LaneVu{} + ((step << 8) + static_cast<unsigned>(b)), rollout, sample,
                   LaneVu{} + iteration};
    lane_philox(c, k0, k1);
    for (int h = 0; h < 2; ++h) {
      const int p = 2 * b + h;  // pair p: normals 2p, 2p + 1
      if (2 * p >= dim) break;
      LaneF a, s;
      lane_box_muller(c[2 * h], c[2 * h + 1], &a, &s);
      z[2 * p] = a;
      if (2 * p + 1 < dim) z[2 * p + 1] = s;
    }
  }
}

// Philox blocks of four counters per lane at once (lane_philox of each): the four chains of
// rounds interleaved, so that they run side by side.
inline void lane_philox4(LaneVu c[4][4], unsigned k0, unsigned k1) {
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k0 += 0x9E3779B9u;
      k1 += 0xBB67AE85u;
    }
#pragma GCC unroll 4
    for (int t = 0; t < 4; ++t) {
      LaneVu hi0, lo0, hi1, lo1;
      lane_mulhilo(0xD2511F53u, c[t][0], hi0, lo0);
      lane_mulhilo(0xCD9E8D57u, c[t][2], hi1, lo1);
      const LaneVu n0 = hi1 ^ c[t][1] ^ k0, n2 = hi0 ^ c[t][3] ^ k1;
      c[t][0] = n0;
      c[t][1] = lo1;
      c[t][2] = n2;
      c[t][3] = lo0;
    }
  }
}

// The first B Philox blocks of the streams (purpose's key k0, k1; iteration, sample, rollout) of
// the four steps step0 .. step0 + 3, block b of step step0 + q at out[q][b], by lane_philox4:
// what RngStream computes for them (philox.hpp's counter layout), for RngStream::ahead.
template <int B>
inline void lane_first_blocks4(unsigned k0, unsigned k1, unsigned iteration, LaneVu sample,
                               LaneVu rollout, unsigned step0, LaneVu out[4][B][4]) {
  for (int b = 0; b < B; ++b) {
    LaneVu c[4][4];
    for (int q = 0; q < 4; ++q) {
      c[q][0] = LaneVu{} + (((step0 + static_cast<unsigned>(q)) << 8) + static_cast<unsigned>(b));
      c[q][1] = rollout;
      c[q][2] = sample;
      c[q][3] = LaneVu{} + iteration;
    }
    lane_philox4(c, k0, k1);
    for (int q = 0; q < 4; ++q)
      for (int j = 0; j < 4; ++j) out[q][b][j] = c[q][j];
  }
}

// lane_step_normals of steps step0 .. step0 + nsteps - 1, step q's normals at z[q * stride];
// where a step takes one Philox block (dim <= 4), the blocks of four steps at a time by
// lane_philox4. The same draws.
inline void lane_steps_normals(unsigned k0, unsigned k1, unsigned iteration, LaneVu sample,
                               LaneVu rollout, unsigned step0, int nsteps, int dim, LaneF* z,
                               int stride) {
  int q = 0;
  if (dim <= 4) {
    for (; q + 4 <= nsteps; q += 4) {
      LaneVu c[4][1][4];  // each step's one block
      lane_first_blocks4<1>(k0, k1, iteration, sample, rollout, step0 + static_cast<unsigned>(q),
                            c);
      for (int t = 0; t < 4; ++t) {
        LaneF* zt = z + (q + t) * stride;
        for (int h = 0; 2 * h < dim; ++h) {  // pair h: normals 2h, 2h + 1
          LaneF a, b;
          lane_box_muller(c[t][0][2 * h], c[t][0][2 * h + 1], &a, &b);
          zt[2 * h] = a;
          if (2 * h + 1 < dim) zt[2 * h + 1] = b;
        }
      }
    }
  }
  for (; q < nsteps; ++q)
    lane_step_normals(k0, k1, iteration, sample, rollout, step0 + static_cast<unsigned>(q), dim,
                      z + q * stride);
}

inline LaneM all_lanes() { return {LaneVi{} - 1}; }
// Whether every lane's condition holds.
inline bool every_lane(LaneM m) {
  int r = -1;
  for (int l = 0; l < kLanes; ++l) r &= m.v[l];
  return r == -1;
}

// philox.hpp's RngStream for kLanes streams that differ in their rollout (or sample) index,
// for noise plugins compiled in lanes. While every lane has drawn the same words (the usual
// case: Gaussian, uniform, impulse draws) the position in the stream is one for all lanes.
// A draw for some lanes only (the masked uniform(m) and normal(m): a rejection loop, whose
// lanes accept after different numbers of tries) moves the stream into per-lane positions:
// from then on each lane's block counter, word position and Box-Muller spare are its own, so
// that lane i draws exactly the words the scalar RngStream of its rollout draws.
struct RngStream {
  unsigned k0, k1;
  unsigned c0;  // step << 8 | block
  LaneVu c1, c2;
  unsigned c3;
  LaneVu buf[4] = {};
  int pos = 4;
  int has_spare = 0;
  LaneF spare;
  // Per lane, once `diverged`: the block counter (c0), the word position, the spare's presence.
  bool diverged = false;
  LaneVu c0v;
  LaneVi posv;
  LaneM sparev;

  RngStream(unsigned long long seed, unsigned purpose, unsigned iteration, LaneVu sample,
            LaneVu rollout, unsigned step)
      : c0(step << 8), c1(rollout), c2(sample), c3(iteration) {
    lane_stream_key(seed, purpose, k0, k1);
  }

  // The stream's next n_ahead blocks, already computed (lane_philox4 of several streams at
  // once), block b at ahead[b]; taken before any block is computed here. The same bits.
  const LaneVu (*ahead)[4] = nullptr;
  int n_ahead = 0;

  LaneVu next_u32() {
    if (diverged) return next_u32(all_lanes());
    if (pos == 4) {
      if (n_ahead > 0) {
        for (int j = 0; j < 4; ++j) buf[j] = (*ahead)[j];
        ++ahead;
        --n_ahead;
      } else {
        buf[0] = LaneVu{} + c0;
        buf[1] = c1;
        buf[2] = c2;
        buf[3] = LaneVu{} + c3;
        lane_philox(buf, k0, k1);
      }
      c0 += 1u;
      pos = 0;
    }
    return buf[pos++];
  }
  // The next word of the lanes in m (the others' positions stay; their value is unspecified).
  // The shared position copied into every lane's, from now on each lane's own.
  void diverge() {
    n_ahead = 0;  // per-lane blocks from here on are computed per lane
    c0v = LaneVu{} + c0;
    posv = LaneVi{} + pos;
    sparev = {LaneVi{} - has_spare};
    diverged = true;
  }
  LaneVu next_u32(LaneM m) {
    if (!diverged && !any_true(m)) return LaneVu{};     // no lane draws: positions unchanged
    if (!diverged && every_lane(m)) return next_u32();  // the lanes still agree
    if (!diverged) diverge();
    const LaneVi refill = m.v & (posv == 4);
    if (any_true({refill})) {
      LaneVu b[4] = {c0v, c1, c2, LaneVu{} + c3};
      lane_philox(b, k0, k1);
      for (int j = 0; j < 4; ++j) buf[j] = refill ? b[j] : buf[j];
      c0v += reinterpret_cast<LaneVu>(refill & 1);
      posv = refill ? LaneVi{} : posv;
    }
    const LaneVu w = posv == 0 ? buf[0] : (posv == 1 ? buf[1] : (posv == 2 ? buf[2] : buf[3]));
    posv += m.v & 1;
    return w;
  }
  LaneF uniform() { return lane_uniform(next_u32()); }
  LaneF uniform(LaneM m) { return lane_uniform(next_u32(m)); }
  LaneF normal() {
    if (diverged) return normal(all_lanes());
    if (has_spare) {
      has_spare = 0;
      return spare;
    }
    const LaneVu w1 = next_u32();
    const LaneVu w2 = next_u32();
    LaneF first;
    lane_box_muller(w1, w2, &first, &spare);
    has_spare = 1;
    return first;
  }
  LaneF normal(LaneM m) {
    if (!diverged && !any_true(m)) return LaneF(0.f);  // no lane draws: positions unchanged
    if (!diverged && every_lane(m)) return normal();   // the lanes still agree
    if (!diverged) diverge();
    const LaneM from_spare = m && sparev, fresh = m && !sparev;
    const LaneF kept = spare;
    LaneF first = kept;
    if (any_true(fresh)) {
      const LaneVu w1 = next_u32(fresh);
      const LaneVu w2 = next_u32(fresh);
      LaneF second;
      lane_box_muller(w1, w2, &first, &second);
      spare = choose(fresh, second, spare);
    }
    sparev = choose(m, fresh, sparev);
    return choose(from_spare, kept, first);
  }
};

// The lane forms of distributions.hpp's draws that need no value-dependent control flow.
inline float per_component(const float* v, int n, int i) { return n == 1 ? v[0] : v[i]; }
inline LaneF uniform_draw(RngStream& rng, float lo, float hi) {
  return fminf(fmaxf(lo + (hi - lo) * rng.uniform(), LaneF(lo)), LaneF(hi));
}
inline LaneF uniform_draw(RngStream& rng, float lo, float hi, LaneM m) {
  return fminf(fmaxf(lo + (hi - lo) * rng.uniform(m), LaneF(lo)), LaneF(hi));
}
inline int selected_count(int n_components, int dim) {
  return n_components > 0 ? n_components : dim;
}
// The same draws and operations as distributions.hpp's sphere_normals, the fallback of a zero
// norm chosen per lane; with a mask, drawn where it holds (the other lanes' values are not used).
// radius / |z| from norm2 = |z|^2, z[0] = 1 where norm2 is 0 (both forms' end).
inline LaneF sphere_factor(int m, float radius, LaneF norm2, LaneF* z) {
  if (m == 0) return LaneF(0.f);
  const LaneM ok = norm2 > LaneF(0.f);
  z[0] = choose(ok, z[0], LaneF(1.f));
  norm2 = choose(ok, norm2, LaneF(1.f));
  return LaneF(radius) / sqrtf(norm2);
}
inline LaneF sphere_normals(RngStream& rng, int m, float radius, LaneF* z, LaneM mask) {
  LaneF norm2 = 0.f;
  for (int c = 0; c < m; ++c) {
    z[c] = choose(mask, rng.normal(mask), LaneF(0.f));
    norm2 += z[c] * z[c];
  }
  return sphere_factor(m, radius, norm2, z);
}
// Every lane draws (the stream's shared position while the lanes agree).
inline LaneF sphere_normals(RngStream& rng, int m, float radius, LaneF* z) {
  LaneF norm2 = 0.f;
  for (int c = 0; c < m; ++c) {
    z[c] = rng.normal();
    norm2 += z[c] * z[c];
  }
  return sphere_factor(m, radius, norm2, z);
}
inline void scatter_components(const LaneF* v, LaneF scale, const float* components,
                               int n_components, int dim, LaneF* w) {
  const int m = selected_count(n_components, dim);
  for (int c = 0; c < m; ++c) {
    const int i = n_components > 0 ? static_cast<int>(components[c]) : c;
    if (i < dim) w[i] = scale * v[c];
  }
}

// distributions.hpp's Gamma and Student-t draws in lanes: the same draws and operations per
// lane, the rejection loop as masks (a lane that accepts draws nothing more; the loop ends when
// every lane has accepted or after 16 tries), on the stream's per-lane positions.
struct LogGammaTerms {
  LaneF core;
  LaneF boost;
};
// With a mask: drawn for the lanes where it holds (core = log d, boost = 0 elsewhere).
inline LogGammaTerms log_gamma_terms(RngStream& rng, LaneF shape, LaneM m) {
  LogGammaTerms r;
  r.boost = 0.f;
  const LaneM small = m && shape < 1.f;
  if (any_true(small)) {
    const LaneF u = rng.uniform(small);
    r.boost = choose(small, logf(u) / shape, LaneF(0.f));
    shape = choose(small, shape + 1.f, shape);
  }
  const LaneF d = shape - 1.f / 3.f;
  const LaneF c = 1.f / sqrtf(9.f * d);
  r.core = logf(d);
  LaneM active = m;
  for (int tries = 0; tries < 16 && any_true(active); ++tries) {
    const LaneF x = rng.normal(active);
    const LaneF t = 1.f + c * x;
    const LaneM drawn = active && !(t <= 0.f);
    const LaneF v = t * t * t;
    const LaneF u = rng.uniform(drawn);
    const LaneM accept = drawn && (u < 1.f - 0.0331f * x * x * x * x ||
                                   logf(u) < 0.5f * x * x + d * (1.f - v + logf(v)));
    r.core = choose(accept, logf(d * v), r.core);
    active = active && !accept;
  }
  return r;
}
inline LogGammaTerms log_gamma_terms(RngStream& rng, LaneF shape) {
  return log_gamma_terms(rng, shape, all_lanes());
}
inline LaneF log_gamma_draw(RngStream& rng, LaneF shape) {
  const LogGammaTerms g = log_gamma_terms(rng, shape);
  return g.core + g.boost;
}
inline LaneF student_t_factor(float nu, LaneF log_chi2) {
  return expf(fminf(0.5f * (LaneF(::logf(nu)) - log_chi2), LaneF(80.f)));
}
inline LaneF student_t_factor(LaneF nu, LaneF log_chi2) {
  return expf(fminf(0.5f * (logf(nu) - log_chi2), LaneF(80.f)));
}
inline LaneF student_t_draw(RngStream& rng, float nu) {
  const LaneF z = rng.normal();
  const LaneF log_chi2 = 0.69314718f + log_gamma_draw(rng, LaneF(0.5f * nu));
  return z * student_t_factor(nu, log_chi2);
}

}  // namespace ramppi
