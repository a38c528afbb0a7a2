// The CPU backend: Algorithm 1 over worker threads, plugins called on batches.
//
// Work split: samples are processed in chunks of kChunk; a chunk rolls its samples out
// together (one plugin call per step and plugin for the whole chunk), then runs the N
// disturbed rollouts of each of its samples (one call per step and plugin for all N).
// Every random number comes from Philox keyed by (seed, purpose, iteration, m, n, k), and
// every reduction over samples is a fixed tree: within a chunk in sample order (on the worker
// that rolled the chunk out, while its controls are in that core's cache), then over the
// chunks in chunk order, so results are bit-identical for any thread count.
//
// With [controller.cpu] kernels = "fused", the dynamics and the costs of L rollouts run at once
// in SIMD lanes (L = 16 with AVX-512, else 8), in one generated function per stage
// (cpu_fused_source.cpp, compiled at run time and cached, cpu_fused_jit.cpp): the nominal
// rollouts of L samples, the disturbed rollouts of one sample L at a time. Lanes are fixed groups of sample (or rollout) indices, so results do
// not depend on the thread count either. A config whose plugins cannot be fused runs the
// per-call path, with one warning saying why.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <fmt/format.h>

#include "cpu_fused_jit.hpp"
#include "cpu_fused_source.hpp"
#include "cpu_lanes.hpp"
#include "ramppi/controller.hpp"
#include "ramppi/pipeline_plan.hpp"
#include "ramppi/plugin_host.hpp"
#include "ramppi/sdk/philox.hpp"
#include "ramppi/sdk/risk_samples.hpp"
#include "ramppi/sdk/risk_stage.hpp"
#include "thread_pool.hpp"

namespace ramppi {
namespace {

constexpr int kChunk = 16;

// acc[i] += w u[i] (line 23's weighted sum), compiled for AVX-512, AVX2 and baseline x86-64 and
// picked when the library loads: the same bits either way (a product and a sum, each rounded
// once; no contraction to FMA, which AVX-512 would otherwise allow).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define RAMPPI_WIDE_CLONES \
  __attribute__((optimize("fp-contract=off"), target_clones("avx512f", "avx2", "default")))
#else
#define RAMPPI_WIDE_CLONES
#endif
RAMPPI_WIDE_CLONES
void add_weighted(double* acc, const float* u, double w, int n) {
  for (int i = 0; i < n; ++i) acc[i] += w * static_cast<double>(u[i]);
}
RAMPPI_WIDE_CLONES
void add_weighted(double* acc, const double* u, double w, int n) {
  for (int i = 0; i < n; ++i) acc[i] += w * u[i];
}

struct Scratch {
  std::vector<float> x, xn;                       // nominal: [kChunk][nx]
  std::vector<float> z;                           // one sample's exploration normals: [K][nu]
  std::vector<float> rx, rxn, w;                  // risk rollouts: [N][nx]
  std::vector<float> step_cost, L, peak, sorted;  // [N]
  std::vector<float> chunk_L, chunk_peak;         // fused noise: the chunk's [kChunk][N]
  std::vector<float> wk;                          // fused: the disturbances of all steps [K][N][nx]
};

// kernels = "fused" or "auto": generate the lane kernels' source and find them (built in,
// cached or compiled: cpu_fused_jit.hpp); when there are none, the per-call path, and why
// (said once on stderr when loading). compile = false: only look (ramppi validate).
struct FusedChoice {
  detail::FusedKernels kernels;  // loaded when nominal is set
  detail::FusedCpuSource src;
  std::string path;  // which kernels run, and why
};

FusedChoice choose_fused(const ControllerConfig& c, bool compile) {
  const bool automatic = c.settings.cpu.kernels == CpuKernels::automatic;
  const char* setting = automatic ? "auto" : "fused";
  const bool risk = c.risk.enabled && c.settings.rollouts > 0;
  FusedChoice out;
  // First with the noise plugin's math in the lanes too; if that does not compile (a
  // value-dependent draw, no source text), with the noise drawn per batch beforehand.
  std::string why_noise, why;
  for (const bool with_noise : {true, false}) {
    if (!with_noise && (!risk || why.empty())) break;
    detail::FusedCpuSource src = detail::generate_fused_cpu_source(c, with_noise);
    why = src.why_not;
    if (why.empty()) {
      detail::FusedCompileResult r = detail::find_fused_kernels(src.source, c.settings.cpu,
                                                                compile);
      if (compile)
        for (const std::string& w : r.warnings)
          std::fprintf(stderr, "ramppi: %s: warning: %s\n", c.source.string().c_str(), w.c_str());
      if (r.error.empty()) {
        const std::string noise_note =
            why_noise.empty() ? std::string()
                              : fmt::format("; the noise plugin '{}' called per batch: {}",
                                            c.disturbance.noise.name(),
                                            why_noise.substr(0, why_noise.find('\n')));
        if (compile) {
          out.path = fmt::format("{} ({}-lane kernels {}: {}{})", setting, r.kernels.lanes,
                                 detail::describe(r.kernels), r.kernels.file, noise_note);
          if (!why_noise.empty())
            std::fprintf(stderr,
                         "ramppi: %s: controller.cpu.kernels = \"%s\": the noise plugin '%s' "
                         "does not run in SIMD lanes (%s); it is called per batch\n",
                         c.source.string().c_str(), setting, c.disturbance.noise.name().c_str(),
                         why_noise.substr(0, why_noise.find('\n')).c_str());
        } else {
          out.path = fmt::format("{} (fused kernels {}: {}{})", setting,
                                 detail::describe(r.kernels), r.kernels.file, noise_note);
        }
        out.kernels = std::move(r.kernels);
        out.src = std::move(src);
        return out;
      }
      why = r.error;
    }
    if (with_noise) why_noise = why;
  }
  const std::string first_line = why.substr(0, why.find('\n'));
  out.path = fmt::format("{} (not fused: the per-call lanes path: {})", setting, first_line);
  if (compile)
    std::fprintf(stderr,
                 "ramppi: %s: controller.cpu.kernels = \"%s\": no fused kernels: %s; the CPU "
                 "backend runs the per-call lane kernels instead\n",
                 c.source.string().c_str(), setting, automatic ? first_line.c_str() : why.c_str());
  return out;
}

class CpuBackend final : public Backend {
 public:
  explicit CpuBackend(const ControllerConfig& c)
      : c_(c),
        M_(c.settings.samples),
        N_(c.risk.enabled ? c.settings.rollouts : 0),
        K_(c.settings.horizon),
        nx_(c.state_dim()),
        nu_(c.control_dim()),
        pool_(c.settings.threads) {
    const PipelinePlan plan = make_pipeline_plan(c);
    chol_ = plan.chol;
    sigma_inv_ = plan.sigma_inv;
    with_mean_ = plan.with_mean;
    V_ = plan.initial_mean_sequence;
    U_.resize(static_cast<size_t>(M_) * K_ * nu_);
    S_.resize(M_);
    rho_.assign(M_, 0.f);
    St_.resize(M_);
    Vplus_ = V_;
    acc_.resize(static_cast<size_t>(K_) * nu_);
    const int chunks = (M_ + kChunk - 1) / kChunk;
    part_acc_.resize(static_cast<size_t>(chunks) * K_ * nu_);
    part_beta_.resize(chunks);
    part_total_.resize(chunks);
    scratch_.resize(pool_.size());
    for (auto& s : scratch_) {
      s.x.resize(kChunk * nx_);
      s.z.resize(static_cast<size_t>(K_) * nu_);
      s.xn.resize(kChunk * nx_);
      s.rx.resize(static_cast<size_t>(N_) * nx_);
      s.rxn.resize(static_cast<size_t>(N_) * nx_);
      s.w.resize(static_cast<size_t>(N_) * nx_);
      s.step_cost.resize(std::max(N_, kChunk));
      s.L.resize(N_);
      s.peak.resize(N_);
      s.sorted.resize(N_);
    }
    world_ = c.world ? c.world->view() : World{};
    if (c.settings.cpu.kernels == CpuKernels::fused ||
        c.settings.cpu.kernels == CpuKernels::automatic)
      load_fused();
    if (fused_.nominal && !fused_.noise)
      for (auto& s : scratch_) s.wk.resize(static_cast<size_t>(K_) * N_ * nx_);
    if (fused_.risk && fused_.noise)
      for (auto& s : scratch_) {
        s.chunk_L.resize(static_cast<size_t>(kChunk) * N_);
        s.chunk_peak.resize(static_cast<size_t>(kChunk) * N_);
      }
  }

  std::string name() const override { return "cpu"; }

  std::string info() const override {
    return fmt::format("cpu, kernels {}, {} threads", path_, pool_.size());
  }
  std::string kernels() const override { return "cpu " + path_; }
  std::string path_name() const {
    return c_.settings.cpu.kernels == CpuKernels::scalar ? "scalar" : "lanes";
  }

  void reset(std::span<const float> v) override { std::copy(v.begin(), v.end(), V_.begin()); }
  std::vector<float> mean_sequence() const override { return V_; }

  void iterate(std::span<const float> x0, unsigned iteration, std::span<float> u0) override {
    iteration_ = iteration;
    ctx_ = CostContext{};
    ctx_.world = world_;
    ctx_.state_dim = nx_;
    ctx_.dt = c_.settings.dt_s;
    std::copy(x0.begin(), x0.end(), ctx_.x0);
    const int chunks = (M_ + kChunk - 1) / kChunk;
    pool_.run(chunks, [&](int chunk, int worker) {
      const int m0 = chunk * kChunk, m1 = std::min(M_, m0 + kChunk);
      Scratch& s = scratch_[worker];
      if (!fused_.nominal)  // the fused kernel draws the samples itself
        for (int m = m0; m < m1; ++m) sample_controls(m, s.z.data());
      rollout(m0, m1, s);
      risk_of_chunk(m0, m1, s);
      for (int m = m0; m < m1; ++m) {
        St_[m] = finite_or_inf(
            N_ > 0 ? penalised_cost(S_[m], rho_[m], c_.risk.bound, c_.risk.penalty) : S_[m]);
      }
      chunk_update(chunk, m0, m1);
    });
    update(u0);
  }

  void diagnostics(Diagnostics& d) override {
    d.mean_sequence = Vplus_;
    d.cost = S_;
    d.risk = rho_;
    d.total_cost = St_;
    weights(d.weights);
    d.controls = U_;
    d.min_cost = beta_;
    d.penalised = 0;
    d.nonfinite = 0;
    for (int m = 0; m < M_; ++m) {
      d.penalised += N_ > 0 && rho_[m] > c_.risk.bound;
      d.nonfinite += !std::isfinite(St_[m]);
    }
    d.degenerate = degenerate_;
  }

  bool degenerate() const override { return degenerate_; }

 private:
  // Lines 4-9: eps^m_k = chol(Sigma) z, u = v + eps (first (1 - eta) M samples) or eps,
  // clamped to the control limits.
  // zs: [K][nu] scratch for the standard normals (the same bits from either kernel).
  void sample_controls(int m, float* zs) {
    const auto& s = c_.settings;
    float* U = U_.data() + static_cast<size_t>(m) * K_ * nu_;
    float eps[kMaxControlDim] = {0};
    const bool integrated = s.exploration == Exploration::integrated;
    if (s.cpu.kernels != CpuKernels::scalar) {
      detail::stream_normals(s.seed, kRngExploration, iteration_, m, 0, K_, nu_, zs);
    } else {
      for (int k = 0; k < K_; ++k) {
        RngStream rng(s.seed, kRngExploration, iteration_, m, 0, k);
        for (int j = 0; j < nu_; ++j) zs[k * nu_ + j] = rng.normal();
      }
    }
    for (int k = 0; k < K_; ++k) {
      const float* z = zs + k * nu_;
      for (int i = 0; i < nu_; ++i) {
        float e = 0;
        for (int j = 0; j <= i; ++j) e += chol_[i * nu_ + j] * z[j];
        eps[i] = integrated ? eps[i] + e * s.dt_s : e;
        const float mean = m < with_mean_ ? V_[k * nu_ + i] : 0.f;
        U[k * nu_ + i] = clampf(mean + eps[i], s.u_min[i], s.u_max[i]);
      }
    }
  }

  // Lines 10-13: nominal rollouts and S_m = phi(x_K) + sum_k q(x_k) + gamma v_k' Sigma^-1 u_k.
  void rollout(int m0, int m1, Scratch& s) {
    const int n = m1 - m0;
    const int ustride = K_ * nu_;
    if (fused_.nominal) {
      const auto& st = c_.settings;
      FusedNominalArgs a{};
      a.params = fused_params_.data();
      a.weights = fused_weights_.data();
      a.ctx = &ctx_;
      a.u_stride = ustride;
      a.seed = st.seed;
      a.iteration = iteration_;
      a.with_mean = with_mean_;
      a.integrated = st.exploration == Exploration::integrated;
      a.chol = chol_.data();
      a.u_min = st.u_min.data();
      a.u_max = st.u_max.data();
      a.V = V_.data();
      a.sigma_inv = sigma_inv_.data();
      a.gamma = st.gamma;
      a.K = K_;
      a.dt = st.dt_s;
      for (int g = m0; g < m1; g += fused_.lanes) {
        a.n = std::min(fused_.lanes, m1 - g);
        a.sample0 = g;
        a.U = U_.data() + static_cast<size_t>(g) * ustride;
        a.S = S_.data() + g;
        fused_.nominal(&a);
      }
      return;
    }
    const auto& dyn = *c_.dynamics.descriptor().dynamics;
    for (int i = 0; i < n; ++i) std::copy(ctx_.x0, ctx_.x0 + nx_, s.x.data() + i * nx_);
    float* cost = s.step_cost.data();
    std::fill(cost, cost + n, 0.f);
    const float gamma = c_.settings.gamma;
    for (int k = 0; k < K_; ++k) {
      const float* u = U_.data() + static_cast<size_t>(m0) * ustride + k * nu_;
      for (const CostTerm& t : c_.running)
        check_status(t.plugin.descriptor().cost->accumulate(t.plugin.params(), &ctx_, n, s.x.data(),
                                                            u, ustride, k, t.weight, cost),
                     t.plugin, "accumulate (running cost)");
      if (gamma != 0.f) {
        const float* v = V_.data() + k * nu_;
        for (int i = 0; i < n; ++i) {
          const float* ui = u + i * ustride;
          float acc = 0;
          for (int a = 0; a < nu_; ++a)
            for (int b = 0; b < nu_; ++b) acc += v[a] * sigma_inv_[a * nu_ + b] * ui[b];
          cost[i] += gamma * acc;
        }
      }
      check_status(dyn.step(c_.dynamics.params(), n, s.x.data(), u, ustride, c_.settings.dt_s,
                            s.xn.data()),
                   c_.dynamics, "step");
      std::swap(s.x, s.xn);
    }
    for (const CostTerm& t : c_.terminal)
      check_status(t.plugin.descriptor().cost->accumulate(t.plugin.params(), &ctx_, n, s.x.data(),
                                                          nullptr, 0, K_, t.weight, cost),
                   t.plugin, "accumulate (terminal cost)");
    for (int i = 0; i < n; ++i) S_[m0 + i] = cost[i];
  }

  // rho_m for the samples m0 .. m1 - 1 of a chunk (0 without risk rollouts). With the noise
  // fused, the chunk's (m1 - m0) N rollouts run as one list, kLanes at a time across sample
  // boundaries, so no call leaves lanes idle but the chunk's last (the same per-lane operations
  // and streams: the same bits as one sample per call).
  void risk_of_chunk(int m0, int m1, Scratch& s) {
    if (N_ == 0 || !fused_.risk || !fused_.noise) {
      for (int m = m0; m < m1; ++m) rho_[m] = N_ > 0 ? risk_of(m, s) : 0.f;
      return;
    }
    FusedRiskArgs a = risk_args(m0);
    const int total = (m1 - m0) * N_;
    for (int f = 0; f < total; f += fused_.lanes) {
      a.n = std::min(fused_.lanes, total - f);
      a.rollout0 = f;
      a.L = s.chunk_L.data() + f;
      a.peak = s.chunk_peak.data() + f;
      fused_.risk(&a);
    }
    for (int m = m0; m < m1; ++m) {
      const size_t at = static_cast<size_t>(m - m0) * N_;
      rho_[m] = risk_from_losses(s.chunk_L.data() + at, s.chunk_peak.data() + at, s);
    }
  }

  // The fused risk kernel's arguments from sample m on (n, rollout0, w, L and peak per call).
  FusedRiskArgs risk_args(int m) {
    FusedRiskArgs a{};
    a.params = fused_params_.data();
    a.weights = fused_weights_.data();
    a.ctx = &ctx_;
    a.per_sample = N_;
    a.U = U_.data() + static_cast<size_t>(m) * K_ * nu_;
    a.u_stride = K_ * nu_;
    a.seed = c_.settings.seed;
    a.iteration = iteration_;
    a.sample = m;
    a.w_step_stride = N_ * nx_;
    a.g = c_.disturbance.scale.data();
    a.K = K_;
    a.dt = c_.settings.dt_s;
    return a;
  }

  // Lines 14-21 for one sample: N disturbed rollouts under u^m, L^{m,n} = sum_k l(x~_k),
  // variance scaling with B, then the risk plugin's rho_m.
  float risk_of(int m, Scratch& s) {
    const int N = N_;
    const float* U = U_.data() + static_cast<size_t>(m) * K_ * nu_;
    const auto& noise = *c_.disturbance.noise.descriptor().noise;
    if (fused_.risk) {
      const int stride = N * nx_;
      for (int k = 0; k < K_ && !fused_.noise; ++k)
        check_status(noise.sample(c_.disturbance.noise.params(), nx_, N, c_.settings.seed,
                                  kRngDisturbance, iteration_, m, 0, k, s.wk.data() + k * stride),
                     c_.disturbance.noise, "sample");
      FusedRiskArgs a = risk_args(m);
      for (int g = 0; g < N; g += fused_.lanes) {
        a.n = std::min(fused_.lanes, N - g);
        a.rollout0 = g;
        a.w = s.wk.data() + g * nx_;
        a.L = s.L.data() + g;
        a.peak = s.peak.data() + g;
        fused_.risk(&a);
      }
    } else {
      risk_rollouts_per_call(m, U, s);
    }
    return risk_from_losses(s.L.data(), s.peak.data(), s);
  }

  void risk_rollouts_per_call(int m, const float* U, Scratch& s) {
    const int N = N_;
    const auto& dyn = *c_.dynamics.descriptor().dynamics;
    const auto& noise = *c_.disturbance.noise.descriptor().noise;
    for (int n = 0; n < N; ++n) std::copy(ctx_.x0, ctx_.x0 + nx_, s.rx.data() + n * nx_);
    std::fill(s.L.begin(), s.L.end(), 0.f);
    std::fill(s.peak.begin(), s.peak.end(), -std::numeric_limits<float>::infinity());
    for (int k = 0; k < K_; ++k) {
      const float* u = U + k * nu_;
      float* l = s.step_cost.data();
      std::fill(l, l + N, 0.f);
      for (const CostTerm& t : c_.risk_costs)
        check_status(t.plugin.descriptor().cost->accumulate(t.plugin.params(), &ctx_, N,
                                                            s.rx.data(), u, 0, k, t.weight, l),
                     t.plugin, "accumulate (risk cost)");
      for (int n = 0; n < N; ++n) {
        s.L[n] += l[n];
        s.peak[n] = std::max(s.peak[n], l[n]);
      }
      check_status(noise.sample(c_.disturbance.noise.params(), nx_, N, c_.settings.seed,
                                kRngDisturbance, iteration_, m, 0, k, s.w.data()),
                   c_.disturbance.noise, "sample");
      check_status(dyn.disturbed_step(c_.dynamics.params(), N, s.rx.data(), u, 0, s.w.data(),
                                      c_.disturbance.scale.data(), c_.settings.dt_s, s.rxn.data()),
                   c_.dynamics, "disturbed_step");
      std::swap(s.rx, s.rxn);
    }
  }

  // Lines 18-21 on one sample's N losses L and peaks: variance scaling of L with B (in place),
  // then the risk plugin's rho_m.
  float risk_from_losses(float* L, const float* peak, Scratch& s) {
    const int N = N_;
    double sum = 0;
    for (int n = 0; n < N; ++n) sum += L[n];
    const float mean = static_cast<float>(sum / N);
    const float B = c_.risk.variance_scale;
    for (int n = 0; n < N; ++n) L[n] = variance_scaled(L[n], mean, B);
    RiskSamplesView view{L, peak, s.sorted.data(), N};
    float rho = 0;
    check_status(c_.risk_metric.descriptor().risk->evaluate(c_.risk_metric.params(), &view, &rho),
                 c_.risk_metric, "evaluate");
    return rho;
  }

  // Line 23's sums over the samples of one chunk, relative to the chunk's own minimum beta_c:
  // total_c = sum exp(-(S~ - beta_c) / lambda), acc_c = sum exp(-(S~ - beta_c) / lambda) U.
  void chunk_update(int chunk, int m0, int m1) {
    float beta = std::numeric_limits<float>::infinity();
    for (int m = m0; m < m1; ++m) beta = std::min(beta, St_[m]);
    part_beta_[chunk] = beta;
    part_total_[chunk] = 0;
    if (!std::isfinite(beta)) return;  // no finite sample: the chunk weighs nothing
    const int n = K_ * nu_;
    double* acc = part_acc_.data() + static_cast<size_t>(chunk) * n;
    std::fill(acc, acc + n, 0.0);
    const double inv_lambda = 1.0 / c_.settings.lambda;
    double total = 0;
    for (int m = m0; m < m1; ++m) {
      if (!std::isfinite(St_[m])) continue;
      const double w = std::exp(-(static_cast<double>(St_[m]) - beta) * inv_lambda);
      total += w;
      if (w != 0.0) add_weighted(acc, U_.data() + static_cast<size_t>(m) * n, w, n);
    }
    part_total_[chunk] = total;
  }

  // Lines 22-24: beta = min S~, V+ = sum w U / sum w from the chunks' sums (each scaled by
  // exp(-(beta_c - beta) / lambda), in chunk order); then the warm-start shift.
  void update(std::span<float> u0) {
    const int chunks = static_cast<int>(part_beta_.size());
    beta_ = std::numeric_limits<float>::infinity();
    for (int ch = 0; ch < chunks; ++ch) beta_ = std::min(beta_, part_beta_[ch]);
    degenerate_ = !std::isfinite(beta_);
    if (degenerate_) {
      // No finite sample: the fallback keeps V (the last plan, already shifted) as V+.
      Vplus_ = V_;
    } else {
      const int n = K_ * nu_;
      const double inv_lambda = 1.0 / c_.settings.lambda;
      double total = 0;
      std::fill(acc_.begin(), acc_.end(), 0.0);  // allocated once: no allocation per iteration
      for (int ch = 0; ch < chunks; ++ch) {
        if (!std::isfinite(part_beta_[ch])) continue;
        const double scale = std::exp(-(static_cast<double>(part_beta_[ch]) - beta_) * inv_lambda);
        if (scale == 0.0) continue;
        total += scale * part_total_[ch];
        add_weighted(acc_.data(), part_acc_.data() + static_cast<size_t>(ch) * n, scale, n);
      }
      total_ = total;
      for (int i = 0; i < n; ++i) Vplus_[i] = static_cast<float>(acc_[i] / total);
    }
    for (int j = 0; j < nu_; ++j)
      u0[j] = clampf(Vplus_[j], c_.settings.u_min[j], c_.settings.u_max[j]);
    if (c_.settings.shift) {
      for (int k = 0; k + 1 < K_; ++k)
        for (int j = 0; j < nu_; ++j) V_[k * nu_ + j] = Vplus_[(k + 1) * nu_ + j];
      for (int j = 0; j < nu_; ++j) V_[(K_ - 1) * nu_ + j] = Vplus_[(K_ - 1) * nu_ + j];
    } else {
      V_ = Vplus_;
    }
  }

  // The normalised weights w_m = exp(-(S~_m - beta) / lambda) / sum w of the last iteration
  // (diagnostics only: the update sums them per chunk).
  void weights(std::vector<float>& w) const {
    w.assign(M_, 0.f);
    if (degenerate_) return;
    const double inv_lambda = 1.0 / c_.settings.lambda;
    for (int m = 0; m < M_; ++m)
      if (std::isfinite(St_[m]))
        w[m] = static_cast<float>(std::exp(-(static_cast<double>(St_[m]) - beta_) * inv_lambda) /
                                  total_);
  }

  // The fused kernels where the config can have them (choose_fused: built in, cached or
  // compiled), else the per-call path with the reason.
  void load_fused() {
    FusedChoice f = choose_fused(c_, true);
    path_ = f.path;
    if (f.kernels.nominal) {
      fused_ = std::move(f.kernels);
      fused_params_ = f.src.params;
      fused_weights_ = f.src.weights;
    }
  }

  const ControllerConfig& c_;
  int M_, N_, K_, nx_, nu_;
  int with_mean_ = 0;
  detail::ThreadPool pool_;
  std::vector<float> chol_, sigma_inv_;
  std::vector<float> V_, Vplus_, U_, S_, rho_, St_;
  std::vector<double> acc_;       // the update's sum over samples, [K][nu]
  std::vector<double> part_acc_;  // the same per chunk (relative to its beta_c), [chunk][K][nu]
  std::vector<float> part_beta_;  // each chunk's min S~
  std::vector<double> part_total_;
  double total_ = 1;  // the last update's sum of weights (relative to beta_)
  std::vector<Scratch> scratch_;
  detail::FusedKernels fused_;
  std::string path_ = path_name();  // which kernels run, and why
  std::vector<const void*> fused_params_;
  std::vector<float> fused_weights_;
  World world_{};
  CostContext ctx_{};
  unsigned iteration_ = 0;
  float beta_ = 0;
  bool degenerate_ = false;
};

}  // namespace

std::unique_ptr<Backend> make_cpu_backend(const ControllerConfig& config) {
  return std::make_unique<CpuBackend>(config);
}

std::string describe_cpu_kernels(const ControllerConfig& config) {
  switch (config.settings.cpu.kernels) {
    case CpuKernels::scalar: return "scalar";
    case CpuKernels::lanes: return "lanes";
    default: return choose_fused(config, false).path;
  }
}

}  // namespace ramppi
