# Tests of the tool as a whole, through the binary: what crosses every
# command (hardening against hostile input, mutated inputs for every reader,
# the bounds on what inputs may make the tool allocate or compute, clean
# stdout for pipes, how a command's outputs are checked, staged and
# committed, and what its messages say).
roadprof_test(cli_test CLI
  SOURCES hardening_cli_test.cc stdout_cli_test.cc fuzz_cli_test.cc bounds_cli_test.cc
          fields_cli_test.cc outputs_cli_test.cc messages_cli_test.cc calibrate_cli_test.cc
          survey_cli_test.cc
  DEPS roadprof::common roadprof::io roadprof::vehicle roadprof::field roadprof::score
       nlohmann_json::nlohmann_json)
