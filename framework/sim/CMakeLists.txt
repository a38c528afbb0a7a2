# ramppi::sim — the closed-loop simulation; uses ramppi::framework, never the reverse.
file(GLOB sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(ramppi_sim SHARED ${sim_sources})
add_library(ramppi::sim ALIAS ramppi_sim)
set_target_properties(ramppi_sim PROPERTIES EXPORT_NAME sim OUTPUT_NAME ramppi_sim
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(ramppi_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ramppi_sim PUBLIC ramppi_framework PRIVATE Eigen3::Eigen fmt::fmt)
target_compile_features(ramppi_sim PUBLIC cxx_std_20)
target_compile_options(ramppi_sim PRIVATE -Wall -Wextra)
