# Fixture plugins for the plugin-load error tests, built into <build>/test_fixtures/.
set(fixture_dir ${PROJECT_BINARY_DIR}/test_fixtures)
foreach(name nodescriptor badabi rollout_index multiplicative throwing nan_cost undefined
             branchy_noise)
  add_library(fixture_${name} MODULE fixtures/${name}.cpp)
  target_link_libraries(fixture_${name} PRIVATE ramppi::sdk)
  set_target_properties(fixture_${name} PROPERTIES PREFIX "" OUTPUT_NAME ramppi_${name}
    LIBRARY_OUTPUT_DIRECTORY ${fixture_dir} CXX_VISIBILITY_PRESET hidden)
  add_dependencies(test_framework fixture_${name})
endforeach()
target_compile_definitions(test_framework PRIVATE RAMPPI_FIXTURE_DIR="${fixture_dir}")
# test_cpu_lanes.cpp checks the CPU backend's lane helpers (framework/src/cpu_lanes.hpp) directly.
target_include_directories(test_framework PRIVATE ${PROJECT_SOURCE_DIR}/framework/src)
# test_lane_random.cpp compiles the fused kernels' lane headers without AVX (8 lanes in generic
# vectors, passed in memory; the kernels themselves are built for AVX2 or AVX-512): GCC's note
# that such values change the ABI does not apply to functions inlined into one test.
set_source_files_properties(test_lane_random.cpp TARGET_DIRECTORY test_framework
  PROPERTIES COMPILE_OPTIONS -Wno-psabi)
