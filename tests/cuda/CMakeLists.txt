# A plugin whose device code is host-only C++: the JIT must reject it, naming the plugin.
add_library(fixture_hostonly MODULE fixtures/hostonly.cpp)
target_link_libraries(fixture_hostonly PRIVATE ramppi::sdk)
set_target_properties(fixture_hostonly PROPERTIES PREFIX "" OUTPUT_NAME ramppi_hostonly
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/test_fixtures CXX_VISIBILITY_PRESET hidden)
add_dependencies(test_cuda fixture_hostonly fixture_multiplicative)
if(TARGET ramppi_cuda)
  add_dependencies(test_cuda ramppi_cuda)
  target_compile_definitions(test_cuda PRIVATE RAMPPI_HAVE_CUDA=1)
endif()
target_compile_definitions(test_cuda PRIVATE RAMPPI_FIXTURE_DIR="${PROJECT_BINARY_DIR}/test_fixtures")
