roadprof_module(road
  SOURCES profile.cc iso8608.cc classify.cc iri.cc track_file.cc crg.cc measured.cc
  DEPS roadprof::common roadprof::io roadprof::signal)
roadprof_test(road_test CLI
  SOURCES test/profile_test.cc test/iso8608_test.cc test/classify_test.cc test/iri_test.cc
          test/road_cli_test.cc test/crg_test.cc
          test/measured_cli_test.cc test/iri_uneven_test.cc
  DEPS roadprof::road)
