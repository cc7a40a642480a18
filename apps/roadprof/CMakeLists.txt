# The roadprof command-line tool. Every command lives in its own cmd_*.cc and
# registers itself (command.h), so adding a command touches no other file.
file(GLOB ROADPROF_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cc)
add_executable(roadprof main.cc command.cc ${ROADPROF_COMMAND_SOURCES})
set_target_properties(roadprof PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_include_directories(roadprof PRIVATE ${PROJECT_SOURCE_DIR})
set(ROADPROF_APP_DEPS roadprof::common roadprof::io)
foreach(module signal road plot vehicle kalman nn train field study)
  if(TARGET roadprof_${module})
    list(APPEND ROADPROF_APP_DEPS roadprof::${module})
  endif()
endforeach()
target_link_libraries(roadprof PRIVATE ${ROADPROF_APP_DEPS} CLI11::CLI11)
# CLI11 is header-only and costs ~8 s of compile per file that includes it:
# parsed once for the whole tool instead.
target_precompile_headers(roadprof PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp> <string> <vector>)
