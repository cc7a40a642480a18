# Tests of the tool as a whole, through the real binary: what crosses
# commands (hardening against hostile input, clean stdout for pipes).
roadprof_test(cli_test CLI
  SOURCES hardening_cli_test.cc stdout_cli_test.cc
  DEPS roadprof::io roadprof::score)
