# One doctest executable per folder of tests/ (sdk, framework, plugins, cli, ...): every
# tests/<folder>/test_*.cpp is compiled into `test_<folder>`, registered with ctest.
find_package(doctest REQUIRED)

add_library(ramppi_test_main STATIC main.cpp)
target_link_libraries(ramppi_test_main PUBLIC doctest::doctest ramppi::framework ramppi::sim ramppi::study Eigen3::Eigen fmt::fmt)
target_compile_definitions(ramppi_test_main PUBLIC
  RAMPPI_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RAMPPI_BINARY_DIR="${PROJECT_BINARY_DIR}"
  RAMPPI_CLI="$<TARGET_FILE:ramppi_cli>")

file(GLOB folders LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(folder ${folders})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${folder})
    file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/test_*.cpp)
    if(sources)
      add_executable(test_${folder} ${sources})
      target_link_libraries(test_${folder} PRIVATE ramppi_test_main)
      add_dependencies(test_${folder} ramppi_plugins ramppi_cli)
      add_test(NAME ${folder} COMMAND test_${folder})
      set_tests_properties(${folder} PROPERTIES ENVIRONMENT "RAMPPI_PLUGIN_PATH=" TIMEOUT 900)
    endif()
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt)
      add_subdirectory(${folder})
    endif()
  endif()
endforeach()
