# Helpers that keep every module's CMakeLists.txt to a few lines.

# roadprof_module(NAME SOURCES a.cc b.cc DEPS roadprof::common Eigen3::Eigen)
# Defines the static library roadprof_NAME with alias roadprof::NAME.
# Headers are included as "roadprof/NAME/x.h" from the repository root.
function(roadprof_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(roadprof_${name} STATIC ${ARG_SOURCES})
  add_library(roadprof::${name} ALIAS roadprof_${name})
  target_include_directories(roadprof_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(roadprof_${name} PUBLIC ${ARG_DEPS})
  set_target_properties(roadprof_${name} PROPERTIES UNITY_BUILD ${ROADPROF_UNITY})
endfunction()

# The headers nearly every file includes. ROADPROF_PCH precompiles them once
# for all test targets (the first one compiles them, the others reuse that:
# their compile flags are the same); their parse was about a quarter of a
# test batch's compile. The tool precompiles them too (apps/roadprof). The
# libraries do not: GCC 12 then reports its std::string false positives
# (-Warray-bounds, -Wstringop-overflow: GCC bug 105329's family) from the
# precompiled standard headers, which are no longer system headers to those
# warnings. The test code, precompiled, goes without those two warnings; the
# libraries and the tool keep every warning as an error.
set(ROADPROF_PCH_HEADERS <Eigen/Dense> <nlohmann/json.hpp> <algorithm> <cmath> <cstdint> <cstdio>
    <filesystem> <functional> <limits> <map> <memory> <optional> <sstream> <string>
    <string_view> <vector>)

# roadprof_test(NAME [CLI] SOURCES x_test.cc DEPS roadprof::road)
# A GoogleTest executable registered with ctest (one ctest entry per TEST).
# Tests get ROADPROF_DATA_DIR (the repository's data/) and ROADPROF_GNUPLOT as
# compile definitions. CLI: the tests run the roadprof binary, so they get
# ROADPROF_CLI (its path; roadprof/testing/cli.h's RunCli needs it) and are
# built after it; without CLI a test target does not wait for the tool.
# A no-op when ROADPROF_BUILD_TESTS is OFF, so module files need no guards.
function(roadprof_test name)
  if(NOT ROADPROF_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "CLI" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} roadprof::testing GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    ROADPROF_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    ROADPROF_GNUPLOT="${GNUPLOT_EXECUTABLE}")
  if(ARG_CLI)
    target_compile_definitions(${name} PRIVATE ROADPROF_CLI="$<TARGET_FILE:roadprof>")
    add_dependencies(${name} roadprof)
  endif()
  # The test code itself is compiled at ROADPROF_TEST_OPT (-O1 unless set;
  # the last -O wins): what the tests run is the libraries' code, built as
  # users build it.
  target_compile_options(${name} PRIVATE ${ROADPROF_TEST_OPT})
  set_target_properties(${name} PROPERTIES UNITY_BUILD ${ROADPROF_UNITY})
  if(ROADPROF_PCH)
    if(name STREQUAL "common_test")
      target_precompile_headers(${name} PRIVATE ${ROADPROF_PCH_HEADERS} <gtest/gtest.h>)
    else()
      target_precompile_headers(${name} REUSE_FROM common_test)
    endif()
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${name} PRIVATE -Wno-array-bounds -Wno-stringop-overflow)
    endif()
  endif()
  include(GoogleTest)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "ROADPROF_GNUPLOT=${GNUPLOT_EXECUTABLE}")
endfunction()
