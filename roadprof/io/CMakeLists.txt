roadprof_module(io
  SOURCES atomic_file.cc csv.cc fields.cc json_file.cc text.cc toml_file.cc
  DEPS roadprof::common nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
roadprof_test(io_test
  SOURCES test/csv_test.cc test/atomic_file_test.cc test/fields_test.cc test/toml_file_test.cc test/json_file_test.cc test/text_test.cc
  DEPS roadprof::io)
