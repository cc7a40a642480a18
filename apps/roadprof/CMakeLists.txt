# The roadprof command-line tool. Every command lives in its own cmd_*.cc and
# registers itself (command.h), so a new command is one file and one line here.
add_executable(roadprof main.cc command.cc
  cmd_road.cc cmd_vehicle.cc cmd_simulate.cc cmd_psd.cc cmd_iri.cc cmd_classify.cc
  cmd_train.cc cmd_estimate.cc cmd_evaluate.cc cmd_reproduce.cc cmd_calibrate.cc)
set_target_properties(roadprof PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_include_directories(roadprof PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(roadprof PRIVATE
  roadprof::common roadprof::io roadprof::signal roadprof::road roadprof::plot roadprof::vehicle
  roadprof::score roadprof::kalman roadprof::nn roadprof::train roadprof::calibrate roadprof::field
  roadprof::study
  CLI11::CLI11)
# CLI11 is header-only and costs ~8 s of compile per file that includes it:
# parsed once for the whole tool instead, with the headers every library
# file includes (cmake/roadprof.cmake).
target_precompile_headers(roadprof PRIVATE <CLI/CLI.hpp> ${ROADPROF_PCH_HEADERS})
# In unity batches too (each command's file has a namespace of its own):
# what is left per file is CLI11's inline code, emitted once per batch.
# Two batches, so both cores of a small machine compile the tool.
set_target_properties(roadprof PROPERTIES UNITY_BUILD ${ROADPROF_UNITY} UNITY_BUILD_BATCH_SIZE 7)

add_subdirectory(test)
