roadprof_module(vehicle
  SOURCES force_elements.cc gps.cc params.cc model.cc run_speed.cc run_stream.cc sensors.cc simulate.cc speed_profile.cc
          tyre_contact.cc
          variant.cc
  DEPS roadprof::common roadprof::io roadprof::road roadprof::signal)
roadprof_test(vehicle_test CLI
  SOURCES test/alloc_test.cc test/cli_test.cc test/model_test.cc test/params_test.cc test/sensors_test.cc
          test/simulate_test.cc test/speed_profile_test.cc test/tyre_contact_test.cc
          test/run_speed_test.cc test/variant_test.cc test/gps_test.cc test/run_stream_test.cc
  DEPS roadprof::vehicle)
