roadprof_module(kalman
  SOURCES road_smoother.cc
  DEPS roadprof::common roadprof::io roadprof::vehicle Eigen3::Eigen)
roadprof_test(kalman_test CLI
  SOURCES test/road_smoother_test.cc test/adaptive_test.cc test/kalman_cli_test.cc
          test/sensor_smoother_test.cc test/sensors_cli_test.cc test/long_run_test.cc
          test/stream_smoother_test.cc test/stream_cli_test.cc
  DEPS roadprof::kalman roadprof::road roadprof::signal roadprof::score)
