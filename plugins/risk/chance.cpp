// Chance constraint P(unsafe) <= delta: rho = the fraction of the N rollouts that are unsafe,
// so the framework's bound C_u plays the role of delta (penalty when rho > delta).
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(ChanceRisk,
struct ChanceRisk {
  enum Mode { kTotal = 0, kAnyStep = 1 };
  struct Params {
    int mode = kAnyStep;
    float threshold = 0.5f;
  };
  template <class Samples>
  RAMPPI_HD static float evaluate(const Params& p, const Samples& s) {
    const int n = s.size();
    if (n == 0) return 0.f;
    // p.mode is the same for every thread of a block, so this branch does not diverge.
    const int unsafe = p.mode == kTotal ? s.count_greater(p.threshold)
                                        : s.count_peak_greater(p.threshold);
    return static_cast<float>(unsafe) / static_cast<float>(n);
  }
};
)

RAMPPI_PARAMS(ChanceRisk,
  RAMPPI_PARAM_ENUM(mode, "total,any_step",
                    "what makes a rollout unsafe: \"total\": its risk cost L > threshold; "
                    "\"any_step\": some step's running risk cost l(x~_k) > threshold"),
  RAMPPI_PARAM(threshold, "1", "risk-cost level above which a rollout (total) or a step "
               "(any_step) is unsafe; 0.5 marks a collision with the authors' costs "
               "(smooth boundary step and obstacle indicator, each in [0, 1])",
               ramppi::any()));

RAMPPI_RISK_PLUGIN(ChanceRisk, "chance",
  "Monte-Carlo probability of an unsafe rollout, for a chance constraint P(unsafe) <= delta "
  "(set the controller's C_u = delta). mode \"total\": rho = #{n : L_n > threshold} / N; "
  "mode \"any_step\" (default): rho = #{n : max_k l(x~^{m,n}_k) > threshold} / N, the "
  "per-step peak of the running risk cost. \"total\" sees the costs after the variance "
  "scaling B (the paper's (18)), so use variance_scale = 1 with it; the peaks are not "
  "scaled. Strict '>': a cost equal to the threshold is safe. N = 0 gives 0. rho is in "
  "[0, 1], monotone, not translation-equivariant; standard error sqrt(rho (1 - rho) / N).");
