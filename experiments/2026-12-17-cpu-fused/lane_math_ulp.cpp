// Largest ulp distance of lane_types.hpp's special functions from glibc's scalar ones, over
// a sweep of each function's working range (the ranges the shipped plugins and Box-Muller
// use). Build: g++ -std=c++17 -O2 -march=native -ffp-contract=off -fno-math-errno \
//   -I../../framework/src lane_math_ulp.cpp -o ulp && ./ulp
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "lane_types.hpp"

static long long ulp(float a, float b) {
  int32_t x, y;
  memcpy(&x, &a, 4);
  memcpy(&y, &b, 4);
  if (x < 0) x = INT32_MIN - x;
  if (y < 0) y = INT32_MIN - y;
  return x > y ? (long long)x - y : (long long)y - x;
}

template <class L, class S>
static void sweep(const char* name, float lo, float hi, int n, L lane, S scalar) {
  long long worst = 0, differ = 0;
  float at = lo;
  double max_rel = 0;
  for (int i = 0; i < n; i += ramppi::kLanes) {
    ramppi::LaneF x;
    for (int l = 0; l < ramppi::kLanes; ++l) x.v[l] = lo + (hi - lo) * (float)(i + l) / (float)n;
    const ramppi::LaneF y = lane(x);
    for (int l = 0; l < ramppi::kLanes; ++l) {
      const float r = scalar(x.v[l]);
      const long long u = ulp(y.v[l], r);
      differ += u != 0;
      if (u > worst) worst = u, at = x.v[l];
      const double rel = fabs((double)y.v[l] - r) / (fabs((double)r) > 1e-30 ? fabs((double)r) : 1.0);
      if (fabs(r) > 1e-6 && rel > max_rel) max_rel = rel;
    }
  }
  printf("%-6s [%g, %g]: max %lld ulp (at %g), %.1f %% of %d results differ, max rel %.2e\n", name, lo,
         hi, worst, at, 100.0 * differ / n, n, max_rel);
}

int main() {
  const int n = 1 << 22;
  sweep("sinf", -100.f, 100.f, n, [](ramppi::LaneF x) { return ramppi::sinf(x); }, [](float x) { return sinf(x); });
  sweep("sinf", -1e4f, 1e4f, n, [](ramppi::LaneF x) { return ramppi::sinf(x); }, [](float x) { return sinf(x); });
  sweep("cosf", -100.f, 100.f, n, [](ramppi::LaneF x) { return ramppi::cosf(x); }, [](float x) { return cosf(x); });
  sweep("atanf", -50.f, 50.f, n, [](ramppi::LaneF x) { return ramppi::atanf(x); }, [](float x) { return atanf(x); });
  sweep("logf", 3e-8f, 1.f, n, [](ramppi::LaneF x) { return ramppi::logf(x); }, [](float x) { return logf(x); });
  sweep("expf", -80.f, 80.f, n, [](ramppi::LaneF x) { return ramppi::expf(x); }, [](float x) { return expf(x); });
  sweep("sqrtf", 0.f, 100.f, n, [](ramppi::LaneF x) { return ramppi::sqrtf(x); }, [](float x) { return sqrtf(x); });
  return 0;
}
