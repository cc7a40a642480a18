cmake_minimum_required(VERSION 3.25)
project(roadprof VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ROADPROF_NATIVE "Optimise for this machine's CPU (-march=native)" OFF)
# A user build needs neither GoogleTest, Google Benchmark nor gnuplot at
# configure time; the repository's scripts/test turns tests on.
option(ROADPROF_BUILD_TESTS "Build the GoogleTest suites (needs GoogleTest, gnuplot)" ON)
option(ROADPROF_BUILD_BENCHMARKS "Build the Google Benchmark programs in bench/" ON)
option(ROADPROF_WERROR "Treat compiler warnings as errors (CI)" OFF)
# The Python module (python/, docs/python.md); left out quietly when
# pybind11 or Python's headers are missing.
option(ROADPROF_BUILD_PYTHON "Build the Python module where pybind11 and Python 3 are found" ON)
# Unity build: each module's and each test suite's sources compiled as a few
# merged translation units, so Eigen, toml++, nlohmann-json and GoogleTest
# are parsed once per batch instead of once per file. It cut the library and
# test compile by about a third; scripts/build and scripts/test use it. An
# incremental build recompiles a whole batch, so a developer may turn it off.
# The optimisation of the test code itself (the libraries keep the build
# type's): -O1 compiled 1.5-2x faster than -O3; the sanitizer build of
# scripts/test uses -O0 (its test files compiled about 25 % faster than at
# -O1, and the time the tests spend is in the libraries).
set(ROADPROF_TEST_OPT "-O1" CACHE STRING "Optimisation flag for test code (the last -O wins)")
option(ROADPROF_UNITY "Compile each library and test target as unity batches" OFF)
option(ROADPROF_PCH "Precompile the common headers once for all test targets" OFF)
set(ROADPROF_SANITIZE "" CACHE STRING
    "Comma-separated -fsanitize= list for a checking build, e.g. address,undefined")
set(ROADPROF_NO_SANITIZE "" CACHE STRING
    "Comma-separated -fno-sanitize= list: checks of ROADPROF_SANITIZE's groups left out")
add_compile_options(-Wall -Wextra -Wpedantic)
if(ROADPROF_WERROR)
  add_compile_options(-Werror)
endif()
if(ROADPROF_SANITIZE)
  # No recovery: the first report fails the test that triggered it.
  add_compile_options(-fsanitize=${ROADPROF_SANITIZE} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${ROADPROF_SANITIZE})
  if(ROADPROF_NO_SANITIZE)
    add_compile_options(-fno-sanitize=${ROADPROF_NO_SANITIZE})
  endif()
  # GCC's flow analysis under the sanitizers reports std::optional members
  # as maybe uninitialized (GCC bug 80635); the Release build keeps the
  # warning, where it is an error.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()
# GCC 12 reports false -Wrestrict overlaps inside std::string's operator+
# (GCC bug 105329); the code is fine and the noise would hide real warnings.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-restrict)
endif()
if(ROADPROF_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(Boost 1.74 REQUIRED)
if(ROADPROF_BUILD_TESTS)
  find_package(GTest REQUIRED)
  # Figures are drawn by gnuplot at run time; the tests draw some.
  find_program(GNUPLOT_EXECUTABLE gnuplot REQUIRED)
  enable_testing()
endif()
if(ROADPROF_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

include(cmake/roadprof.cmake)

# Library modules, in dependency order (DESIGN.md, "Modules").
set(ROADPROF_MODULES common io signal road plot vehicle score kalman nn train calibrate field study)
foreach(module ${ROADPROF_MODULES} testing)
  add_subdirectory(roadprof/${module})
endforeach()

add_subdirectory(apps/roadprof)
if(ROADPROF_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(ROADPROF_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
