roadprof_module(calibrate
  SOURCES calibrate.cc
  DEPS roadprof::common roadprof::io roadprof::road roadprof::vehicle roadprof::train)
roadprof_test(calibrate_test
  SOURCES test/calibrate_test.cc
  DEPS roadprof::calibrate)
