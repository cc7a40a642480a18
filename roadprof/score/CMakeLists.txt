roadprof_module(score
  SOURCES run_identity.cc estimate_file.cc metrics.cc evaluation.cc
  DEPS roadprof::common roadprof::io roadprof::signal roadprof::road roadprof::vehicle
       nlohmann_json::nlohmann_json)
roadprof_test(score_test CLI
  SOURCES test/metrics_test.cc test/evaluation_test.cc test/evaluate_cli_test.cc
          test/estimated_tracks_test.cc test/estimate_stream_test.cc
  DEPS roadprof::score)
