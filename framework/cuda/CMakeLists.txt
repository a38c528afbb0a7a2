# libramppi_cuda.so: the CUDA backend, dlopen'ed by the framework for backend = "cuda".
# It links NVRTC only; the driver (libcuda.so.1) is opened at run time, so this library
# loads, and fused kernels compile, on machines without a GPU (CI compiles every shipped
# plugin's device code this way).
set(sdk ${PROJECT_SOURCE_DIR}/framework/include/ramppi/sdk)
set(dev ${CMAKE_CURRENT_SOURCE_DIR}/device)
set(headers
  hd.hpp=${sdk}/hd.hpp philox.hpp=${sdk}/philox.hpp distributions.hpp=${sdk}/distributions.hpp
  world.hpp=${sdk}/world.hpp
  integrators.hpp=${sdk}/integrators.hpp risk_stage.hpp=${sdk}/risk_stage.hpp
  block_reduce.cuh=${dev}/block_reduce.cuh block_samples.cuh=${dev}/block_samples.cuh
  pipeline_settings.hpp=${dev}/pipeline_settings.hpp
  pipeline.cuh=${dev}/pipeline.cuh)
set(deps)
foreach(e ${headers})
  string(REPLACE "=" ";" p ${e})
  list(GET p 1 f)
  list(APPEND deps ${f})
endforeach()
string(REPLACE ";" "|" headers_arg "${headers}")
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_headers.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/embedded_headers.cpp
          "-DHEADERS=${headers_arg}" -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_headers.cmake
  DEPENDS ${deps} ${CMAKE_CURRENT_SOURCE_DIR}/embed_headers.cmake
  COMMENT "Embedding the device headers for NVRTC" VERBATIM)

add_library(ramppi_cuda SHARED cuda_backend.cpp driver_api.cpp jit.cpp kernel_source.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/embedded_headers.cpp)
target_include_directories(ramppi_cuda PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${dev} ${sdk}
  ${CUDAToolkit_INCLUDE_DIRS})
target_link_libraries(ramppi_cuda PRIVATE ramppi_framework fmt::fmt CUDA::nvrtc ${CMAKE_DL_LIBS})
set_target_properties(ramppi_cuda PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/framework
  BUILD_RPATH "${CUDAToolkit_LIBRARY_DIR}" INSTALL_RPATH "${CUDAToolkit_LIBRARY_DIR}")
target_compile_options(ramppi_cuda PRIVATE -Wall -Wextra)
install(TARGETS ramppi_cuda LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
set(RAMPPI_HAVE_CUDA ON PARENT_SCOPE)
