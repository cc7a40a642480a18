configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/roadprof/common/version.h @ONLY)
roadprof_module(common
  SOURCES error.cc progress.cc rng.cc
  DEPS Eigen3::Eigen)
target_include_directories(roadprof_common PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
roadprof_test(common_test
  SOURCES test/clock_test.cc test/error_test.cc test/rng_test.cc
  DEPS roadprof::common)
