roadprof_module(study
  SOURCES definition.cc report.cc figures.cc reproduce.cc results_folder.cc
          field_definition.cc field_study.cc field_report.cc survey_batch.cc stream_estimate.cc
  DEPS roadprof::common roadprof::io roadprof::signal roadprof::road roadprof::plot
       roadprof::train roadprof::nn roadprof::vehicle roadprof::kalman roadprof::field
       roadprof::score roadprof::calibrate nlohmann_json::nlohmann_json)
roadprof_test(study_test CLI
  SOURCES test/definition_test.cc test/reproduce_test.cc test/results_folder_test.cc
          test/field_study_test.cc test/field_cli_test.cc test/field_sensors_test.cc
          test/field_train_cli_test.cc test/stream_survey_test.cc
  DEPS roadprof::study)
