// The statistics the simulation, the studies and the benchmarks report: one definition each.
#pragma once
#include <vector>

namespace ramppi {

// The q-quantile by nearest rank on the sorted values: v[round(q (n - 1))]; 0 for no values.
double quantile(std::vector<double> v, double q);
float quantile(std::vector<float> v, double q);

// The two-sided 97.5 % point of Student's t with df degrees of freedom (1.96 beyond 30);
// NaN for df <= 0.
double t975(int df);

// Mean and the half-width of its 95 % t interval over the finite values; ci is NaN for fewer
// than two values, mean NaN for none.
struct Stat {
  double mean;
  double ci;
  int n = 0;
};
Stat stat_of(const std::vector<double>& v);

}  // namespace ramppi
