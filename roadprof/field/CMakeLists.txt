roadprof_module(field
  SOURCES distance.cc field_model.cc survey.cc
  DEPS roadprof::common roadprof::io roadprof::signal roadprof::road roadprof::nn roadprof::vehicle
       nlohmann_json::nlohmann_json)
roadprof_test(field_test
  SOURCES test/distance_test.cc test/field_model_test.cc
  DEPS roadprof::field)
