# Tests of the tool as a user runs it (through the binary): how a command's
# outputs are checked, staged and committed, and what its messages say.
roadprof_test(outputs_cli_test CLI SOURCES outputs_cli_test.cc DEPS roadprof::io nlohmann_json::nlohmann_json)
roadprof_test(messages_cli_test CLI SOURCES messages_cli_test.cc)
