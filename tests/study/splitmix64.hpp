// splitmix64, the generator of the study tests' simulated data (lap times, collision counts):
// fixed, so the tests see the same data with every standard library.
#pragma once
#include <cstdint>

namespace ramppi::test {

inline std::uint64_t splitmix64_next(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace ramppi::test
