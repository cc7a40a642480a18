roadprof_module(signal
  SOURCES fft.cc filter.cc stats.cc welch.cc
  DEPS roadprof::common roadprof::io)
roadprof_test(signal_test
  SOURCES test/filter_test.cc test/stats_test.cc test/welch_test.cc
  DEPS roadprof::signal)
