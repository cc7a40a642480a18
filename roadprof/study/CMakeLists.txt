roadprof_module(study
  SOURCES definition.cc metrics.cc report.cc figures.cc reproduce.cc results_folder.cc
          run_identity.cc estimate_file.cc evaluation.cc field_definition.cc field_study.cc field_report.cc
  DEPS roadprof::common roadprof::io roadprof::signal roadprof::road roadprof::plot
       roadprof::train roadprof::nn roadprof::vehicle roadprof::kalman roadprof::field
       nlohmann_json::nlohmann_json)
roadprof_test(study_test CLI
  SOURCES test/definition_test.cc test/metrics_test.cc test/reproduce_test.cc test/evaluate_cli_test.cc
          test/evaluation_test.cc test/stdout_cli_test.cc
          test/field_study_test.cc test/field_cli_test.cc test/field_sensors_test.cc
  DEPS roadprof::study)
