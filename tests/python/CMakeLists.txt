# The Python package's tests (pytest, tests/python/test_*.py) against the build tree's package
# (PYTHONPATH=<build>/python) and CLI. `python` runs all but the pip install into a fresh
# virtual environment, which is `python_install` (it builds the wheel from this build tree).
if(NOT RAMPPI_PYTHON_BUILT)
  return()
endif()
execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy, pytest" RESULT_VARIABLE rc
                OUTPUT_QUIET ERROR_QUIET)
if(NOT rc EQUAL 0)
  message(STATUS "ramppi: ${Python_EXECUTABLE} has no numpy or pytest (python3-numpy, python3-pytest): "
                 "the Python tests are not registered")
  return()
endif()
set(env
  "PYTHONPATH=${PROJECT_BINARY_DIR}/python"
  "RAMPPI_PLUGIN_PATH="
  "RAMPPI_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  "RAMPPI_BINARY_DIR=${PROJECT_BINARY_DIR}"
  "RAMPPI_CLI=$<TARGET_FILE:ramppi_cli>"
  "PYTHONDONTWRITEBYTECODE=1")
add_test(NAME python
  COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider -m "not install"
          ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME python_install
  COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider -m install
          ${CMAKE_CURRENT_SOURCE_DIR}/test_install.py)
set_tests_properties(python python_install PROPERTIES ENVIRONMENT "${env}" TIMEOUT 900)
# The install rebuilds nothing, but it must not run while another test's build is going.
set_tests_properties(python_install PROPERTIES RUN_SERIAL TRUE)
