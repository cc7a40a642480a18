roadprof_module(field
  SOURCES distance.cc field_model.cc survey.cc survey_map.cc
  DEPS roadprof::common roadprof::io roadprof::signal roadprof::road roadprof::nn roadprof::vehicle
       roadprof::plot nlohmann_json::nlohmann_json)
roadprof_test(field_test
  SOURCES test/distance_test.cc test/field_model_test.cc test/survey_map_test.cc
          test/field_stream_test.cc test/survey_stream_test.cc
  DEPS roadprof::field)
