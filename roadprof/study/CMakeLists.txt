roadprof_module(study
  SOURCES definition.cc metrics.cc report.cc figures.cc reproduce.cc results_folder.cc
          run_identity.cc
  DEPS roadprof::common roadprof::io roadprof::signal roadprof::road roadprof::plot
       roadprof::train roadprof::nn roadprof::vehicle roadprof::kalman nlohmann_json::nlohmann_json)
roadprof_test(study_test
  SOURCES test/definition_test.cc test/metrics_test.cc test/reproduce_test.cc test/evaluate_cli_test.cc
  DEPS roadprof::study)
