roadprof_module(kalman
  SOURCES road_smoother.cc
  DEPS roadprof::common roadprof::io roadprof::vehicle Eigen3::Eigen)
# Compiled as itself, not through a unity batch: its StreamSmoother::Impl
# (a class with external linkage) holds types of the file's anonymous
# namespace, which GCC refuses (-Wsubobject-linkage) once the file is
# included into another.
set_source_files_properties(road_smoother.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
roadprof_test(kalman_test CLI
  SOURCES test/road_smoother_test.cc test/adaptive_test.cc test/kalman_cli_test.cc
          test/sensor_smoother_test.cc test/sensors_cli_test.cc test/long_run_test.cc
          test/stream_smoother_test.cc test/stream_cli_test.cc
  DEPS roadprof::kalman roadprof::road roadprof::signal roadprof::score)
