// Generating the fused CUDA source of a controller from the plugins its config names.
//
// The source is: the SDK headers (by #include, served from memory to NVRTC), each plugin's
// math struct as the plugin carries it (descriptor.device_source, once per type, preceded by
// a #line directive naming the plugin so compiler messages point at it), then the hooks
// that call the configured plugin instances with their weights, then the generic kernels
// (device/pipeline.cuh), only those entry points the backend will launch. Float parameters and
// cost weights are read from a constant-memory blob (`ramppi_params`), integer, enum and bool
// parameters are literals; controller.cuda.params = "baked" makes every value a literal.
#pragma once
#include <string>
#include <vector>

#include "ramppi/config.hpp"

namespace ramppi::cuda {

struct FusedSource {
  std::string source;                 // CUDA C++ for NVRTC
  std::vector<unsigned char> params;  // the constant-memory parameter blob (used when not baked)
  std::string plugins;                // "dynamic_bicycle, track_boundary, ..." (for messages)
};

// The entry points a module holds: those of one layout, or all (the compile check).
enum class FusedKernels { all, mppi, mppi_presampled, risk_block, risk_split };

FusedSource generate_fused_source(const ControllerConfig& config,
                                  FusedKernels kernels = FusedKernels::all);

// The in-memory headers NVRTC sees (name, text): the SDK's device headers and pipeline.cuh.
const std::vector<std::pair<std::string, std::string>>& embedded_headers();

}  // namespace ramppi::cuda
