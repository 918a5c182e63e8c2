cmake_minimum_required(VERSION 3.20)
# The version below is the single source of the package version (pyproject.toml reads it).
project(libsed VERSION 0.1.0 LANGUAGES C CXX)  # C: FindHDF5 probes with a C compiler

option(SED_BUILD_TESTS "Build the Catch2 tests" ON)
option(SED_BUILD_PYTHON "Build the pybind11 module pysed._core" OFF)
option(SED_NATIVE "Optimise for the CPU of the build machine (-march=native)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

add_subdirectory(libsed)

if(SED_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

if(SED_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()
