# The Python package (python/): RAMPPI_PYTHON=AUTO builds it when pybind11 (Debian's
# pybind11-dev) and a Python >= 3.11 with its headers and numpy are found; ON builds it
# without checking numpy (the pip build, whose numpy may come later). The interpreter is the
# first `python3` on PATH that imports numpy, else /usr/bin/python3 (-DPython_EXECUTABLE=...
# chooses); the package's tests run with it (tests/python, when it imports numpy and pytest).
if(RAMPPI_PYTHON STREQUAL "OFF")
  return()
endif()
if(NOT Python_EXECUTABLE)
  find_program(ramppi_path_python3 NAMES python3 NO_CACHE)
  foreach(candidate ${ramppi_path_python3} /usr/bin/python3)
    if(EXISTS ${candidate})
      execute_process(COMMAND ${candidate} -c "import numpy" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
      if(rc EQUAL 0)
        set(Python_EXECUTABLE ${candidate} CACHE FILEPATH "The Python of the ramppi package")
        break()
      endif()
    endif()
  endforeach()
endif()
find_package(Python 3.11 COMPONENTS Interpreter Development.Module QUIET)
if(Python_FOUND)
  find_package(pybind11 CONFIG QUIET)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy" RESULT_VARIABLE ramppi_numpy_rc
                  OUTPUT_QUIET ERROR_QUIET)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND OR (RAMPPI_PYTHON STREQUAL "AUTO" AND NOT ramppi_numpy_rc EQUAL 0))
  if(RAMPPI_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "RAMPPI_PYTHON=ON but pybind11 (pybind11-dev) or a Python >= 3.11 with "
                        "its headers (python3-dev) was not found")
  endif()
  message(STATUS "ramppi: pybind11, or a Python >= 3.11 with numpy, not found: no Python package")
  return()
endif()
message(STATUS "ramppi: Python package for ${Python_EXECUTABLE} (pybind11 ${pybind11_VERSION})")
set(RAMPPI_PYTHON_BUILT ON)
add_subdirectory(${PROJECT_SOURCE_DIR}/python ${PROJECT_BINARY_DIR}/python)
