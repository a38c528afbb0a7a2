# ramppi::sdk — header-only plugin SDK (what plugins, in tree or out, compile against).
add_library(ramppi_sdk INTERFACE)
add_library(ramppi::sdk ALIAS ramppi_sdk)
set_target_properties(ramppi_sdk PROPERTIES EXPORT_NAME sdk)
target_include_directories(ramppi_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(ramppi_sdk INTERFACE cxx_std_17)

# ramppi::framework — what an application that embeds a controller links: config, plugin host,
# controller, CPU backend (and the CUDA backend's loader). Links no plugin, no simulation.
file(GLOB framework_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# The headers the CPU backend's fused lane kernels are generated from, embedded as text.
set(fused_header_list)
set(fused_header_deps)
foreach(h include/ramppi/sdk/hd.hpp include/ramppi/sdk/world.hpp include/ramppi/sdk/integrators.hpp
          src/lane_types.hpp src/lane_random.hpp src/cpu_fused_abi.hpp)
  get_filename_component(n ${h} NAME)
  list(APPEND fused_header_list "${n}=${CMAKE_CURRENT_SOURCE_DIR}/${h}")
  list(APPEND fused_header_deps ${CMAKE_CURRENT_SOURCE_DIR}/${h})
endforeach()
string(REPLACE ";" "|" fused_headers_arg "${fused_header_list}")
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/cpu_fused_headers.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cpu_fused_headers.cpp
          "-DHEADERS=${fused_headers_arg}" -P ${CMAKE_CURRENT_SOURCE_DIR}/src/embed_fused_headers.cmake
  DEPENDS ${fused_header_deps} ${CMAKE_CURRENT_SOURCE_DIR}/src/embed_fused_headers.cmake
  VERBATIM)
add_library(ramppi_framework SHARED ${framework_sources} ${CMAKE_CURRENT_BINARY_DIR}/cpu_fused_headers.cpp)
add_library(ramppi::framework ALIAS ramppi_framework)
set_target_properties(ramppi_framework PROPERTIES EXPORT_NAME framework OUTPUT_NAME ramppi
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(ramppi_framework PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ramppi_framework
  PUBLIC ramppi_sdk Threads::Threads PkgConfig::TOMLPP fmt::fmt
  PRIVATE Eigen3::Eigen Boost::headers ${CMAKE_DL_LIBS})
target_compile_features(ramppi_framework PUBLIC cxx_std_20)
target_compile_definitions(ramppi_framework PRIVATE
  BOOST_DLL_USE_STD_FS
  RAMPPI_BUILD_PLUGIN_DIR="${RAMPPI_BUILD_PLUGIN_DIR}"
  RAMPPI_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${RAMPPI_INSTALL_PLUGIN_DIR}"
  RAMPPI_BUILD_FUSED_DIR="${RAMPPI_BUILD_FUSED_DIR}"
  RAMPPI_INSTALL_FUSED_DIR="${CMAKE_INSTALL_PREFIX}/${RAMPPI_INSTALL_FUSED_DIR}"
  RAMPPI_BUILD_BACKEND_DIR="${PROJECT_BINARY_DIR}/framework"
  RAMPPI_INSTALL_BACKEND_DIR="${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}"
  RAMPPI_VERSION="${PROJECT_VERSION}")
target_compile_options(ramppi_framework PRIVATE -Wall -Wextra)

# ramppi::sim — the closed-loop simulation: tracks, obstacles, the plant loop and its scoring.
add_subdirectory(sim)
# ramppi::study — studies: study files, points, the runner, results.csv and their aggregation.
add_subdirectory(study)

# The `ramppi` command line tool.
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(ramppi_cli ${cli_sources})
set_target_properties(ramppi_cli PROPERTIES OUTPUT_NAME ramppi RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(ramppi_cli PRIVATE ramppi_framework ramppi_sim ramppi_study fmt::fmt PkgConfig::TOMLPP)
target_include_directories(ramppi_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_compile_options(ramppi_cli PRIVATE -Wall -Wextra)
target_compile_definitions(ramppi_cli PRIVATE RAMPPI_CLI_VERSION="${PROJECT_VERSION}")

# The fused CPU kernels of every shipped config, example and study point, compiled ahead of time
# for AVX-512 and AVX2 (aot/fused_kernels_aot.cpp): one library per distinct generated source
# and lane width, in ${RAMPPI_BUILD_FUSED_DIR}, installed beside the plugins. Runs on every
# build where its inputs changed; compiles only what changed (a library's name is its source's
# hash).
if(RAMPPI_BUILD_FUSED_KERNELS AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_executable(ramppi_fused_aot aot/fused_kernels_aot.cpp)
  target_link_libraries(ramppi_fused_aot PRIVATE ramppi_framework ramppi_sim ramppi_study fmt::fmt
                        PkgConfig::TOMLPP)
  target_include_directories(ramppi_fused_aot PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src
                             ${CMAKE_CURRENT_SOURCE_DIR}/study/src)
  file(GLOB aot_configs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/configs/*.toml
       ${PROJECT_SOURCE_DIR}/configs/bench/*.toml ${PROJECT_SOURCE_DIR}/configs/examples/*.toml
       ${PROJECT_SOURCE_DIR}/configs/studies/*.toml)
  cmake_host_system_information(RESULT aot_jobs QUERY NUMBER_OF_PHYSICAL_CORES)
  # Rerun when what the sources are generated from changes: the plugins' code, the SDK and lane
  # headers, the generator, the configs and tracks; not on every build.
  file(GLOB_RECURSE aot_inputs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/plugins/*.cpp
       ${PROJECT_SOURCE_DIR}/plugins/*.hpp ${CMAKE_CURRENT_SOURCE_DIR}/include/ramppi/sdk/*.hpp
       ${PROJECT_SOURCE_DIR}/configs/tracks/*.toml)
  add_custom_command(OUTPUT ${RAMPPI_BUILD_FUSED_DIR}/stamp
    COMMAND ramppi_fused_aot ${RAMPPI_BUILD_FUSED_DIR} ${CMAKE_CXX_COMPILER} ${aot_jobs} ${aot_configs}
    COMMAND ${CMAKE_COMMAND} -E touch ${RAMPPI_BUILD_FUSED_DIR}/stamp
    DEPENDS ramppi_fused_aot ${aot_configs} ${aot_inputs} ${fused_header_deps}
            ${CMAKE_CURRENT_SOURCE_DIR}/src/cpu_fused_source.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/cpu_fused_jit.cpp
    COMMENT "Fused CPU kernels of the shipped configs"
    VERBATIM)
  add_custom_target(ramppi_fused_kernels ALL DEPENDS ${RAMPPI_BUILD_FUSED_DIR}/stamp)
  add_dependencies(ramppi_fused_kernels ramppi_plugins)
  install(DIRECTORY ${RAMPPI_BUILD_FUSED_DIR}/ DESTINATION ${RAMPPI_INSTALL_FUSED_DIR}
          FILES_MATCHING PATTERN "fused-*.so" PATTERN "fused-*.so.sum" PATTERN "fused-*.nofuse"
          PATTERN "prelude.hpp" PATTERN "prelude.hpp.gch" PATTERN "prelude.hpp.gch.sum"
          PATTERN "tmp-*" EXCLUDE)
endif()
