// Mean-upper-semideviation risk (Ogryczak & Ruszczynski): rho = mean + kappa * sqrt(mean((L - mean)+^2)).
// Unlike mean + kappa std it only counts deviations above the mean, and for kappa in [0, 1]
// it is a coherent risk measure. Written outside ramppi's tree, against the installed SDK.
#include <ramppi/plugin.hpp>

RAMPPI_DEVICE_CODE(UpperSemideviation,
struct UpperSemideviation {
  struct Params {
    float kappa = 1.f;
  };
  struct UpperSquare {
    float mean;
    RAMPPI_HD float operator()(float l) const {
      const float d = l - mean;
      return d > 0.f ? d * d : 0.f;
    }
  };
  template <class Samples>
  RAMPPI_HD static float evaluate(const Params& p, const Samples& s) {
    const int n = s.size();
    if (n == 0) return 0.f;
    const float mean = s.mean();
    const UpperSquare f{mean};
    return mean + p.kappa * sqrtf(s.sum_of(f) / n);
  }
};
)

RAMPPI_PARAMS(UpperSemideviation,
  RAMPPI_PARAM(kappa, "1", "weight of the upper semideviation; coherent for kappa in [0, 1]",
               ramppi::closed(0.0, 1.0)));

RAMPPI_RISK_PLUGIN(UpperSemideviation, "upper_semideviation",
  "Mean-upper-semideviation: mean + kappa sqrt(mean((L - mean)+^2)), an out-of-tree example.");
