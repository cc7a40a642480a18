roadprof_module(nn
  SOURCES delays.cc mlp.cc model_file.cc narx.cc narx_closed_problem.cc narx_problem.cc narx_trainer.cc run_data.cc scaling.cc
  DEPS roadprof::common roadprof::io roadprof::train roadprof::vehicle nlohmann_json::nlohmann_json)
roadprof_test(nn_test
  SOURCES test/mlp_test.cc test/narx_test.cc test/narx_problem_test.cc test/narx_train_test.cc test/nn_cli_test.cc test/run_data_test.cc

  DEPS roadprof::nn roadprof::io)
# Its own executable: it interposes malloc to count allocations.
roadprof_test(nn_alloc_test
  SOURCES test/alloc_test.cc
  DEPS roadprof::nn)
