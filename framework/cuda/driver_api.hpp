// The CUDA driver API, loaded at run time from libcuda.so.1 (the driver), so that
// libramppi_cuda.so loads — and NVRTC compiles — on machines without a GPU driver.
// Every call goes through RAMPPI_CU(call), which names the call and the place on failure.
#pragma once
#include <cuda.h>

#include <string>

namespace ramppi::cuda {

struct Driver {
#define RAMPPI_DRIVER_FN(name) decltype(&::name) name = nullptr;
#include "driver_functions.inc"
#undef RAMPPI_DRIVER_FN
};

// Loads the driver once; throws BackendError("no CUDA driver: ...") when it is absent.
const Driver& driver();

// Throws BackendError "cuda call `expr` failed at file:line: CUDA_ERROR_...: description".
void check(CUresult r, const char* expr, const char* file, int line);

}  // namespace ramppi::cuda

#define RAMPPI_CU(expr) ::ramppi::cuda::check((expr), #expr, __FILE__, __LINE__)
