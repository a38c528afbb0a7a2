// The CPU backend's fused lane kernels: one C++ source, generated from the same plugin source
// text the CUDA backend gives NVRTC (the RAMPPI_DEVICE_CODE strings), with every rollout of a
// call in its own SIMD lane (float read as ramppi::LaneF, lane_types.hpp). The Params structs
// stay scalar (the host's bytes are passed as they are).
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "ramppi/config.hpp"

namespace ramppi::detail {

struct FusedCpuSource {
  std::string source;               // empty when the config cannot be fused
  std::string why_not;              // then: which plugin, and why
  std::vector<const void*> params;  // FusedNominalArgs::params, in the source's order
  std::vector<float> weights;       // FusedNominalArgs::weights, likewise
  std::string plugins;              // the fused plugins' names, for messages
};

// fuse_noise: the noise plugin's math also in the lanes (else its batch entry point fills w).
FusedCpuSource generate_fused_cpu_source(const ControllerConfig& c, bool fuse_noise);

// The embedded header texts (name, text): hd.hpp, world.hpp, integrators.hpp, lane_types.hpp,
// cpu_fused_abi.hpp (generated at build time by embed_fused_headers.cmake).
const std::vector<std::pair<std::string, std::string>>& fused_headers();

}  // namespace ramppi::detail
