roadprof_module(vehicle
  SOURCES force_elements.cc params.cc model.cc simulate.cc speed_profile.cc tyre_contact.cc variant.cc
  DEPS roadprof::common roadprof::io roadprof::road roadprof::signal)
file(GLOB VEHICLE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/*_test.cc)
roadprof_test(vehicle_test CLI
  SOURCES ${VEHICLE_TESTS}
  DEPS roadprof::vehicle)
