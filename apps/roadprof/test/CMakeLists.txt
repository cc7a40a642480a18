# Tests of the tool as a whole, through the binary: what crosses every
# command (mutated inputs for every reader, the bounds on what inputs may
# make the tool allocate or compute).
roadprof_test(roadprof_cli_test CLI
  SOURCES fuzz_cli_test.cc bounds_cli_test.cc
  DEPS roadprof::common roadprof::io roadprof::vehicle roadprof::field)
