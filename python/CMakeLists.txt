# The Python module `roadprof` (docs/python.md): pybind11 bindings over the
# library, built into build/python/roadprof/ so that
# `PYTHONPATH=build/python python3 -c "import roadprof"` works from a build.
# Without pybind11 or Python's headers the module is left out, quietly: a
# plain build needs neither.
#
# Debian's interpreter first (the one scripts/setup gives numpy and pytest),
# not whichever python3 comes first on PATH (pyenv, conda); a user may pass
# -DPython3_EXECUTABLE=... to build for another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "roadprof: Python module not built (needs pybind11-dev and python3-dev)")
  return()
endif()

# NO_EXTRAS: no link-time optimisation (and no strip). The calls cross into
# the static libraries, compiled as usual; LTO over all of them made the
# module's link take minutes of a cold build.
pybind11_add_module(roadprof_python MODULE NO_EXTRAS
  roadprof_py.cc bind_road.cc bind_run.cc)
target_include_directories(roadprof_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(roadprof_python PRIVATE
  roadprof::common roadprof::io roadprof::signal roadprof::road roadprof::vehicle
  roadprof::score roadprof::kalman roadprof::nn roadprof::field)
# The static libraries are linked into a shared object: position-independent
# code. -fno-semantic-interposition keeps the inlining -fPIC would forbid
# (a global function may not be interposed within its own library), so the
# tool's code stays as fast as without.
# Every module, not only those the module links today: a dependency added
# later (field on plot) must not break the link.
foreach(module ${ROADPROF_MODULES})
  set_target_properties(roadprof_${module} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(roadprof_${module} PRIVATE -fno-semantic-interposition)
  endif()
endforeach()
set_target_properties(roadprof_python PROPERTIES
  OUTPUT_NAME _roadprof
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/roadprof)
# The pure-Python part of the package beside the extension; the stubs
# (roadprof.pyi) as the extension's, _roadprof.pyi, which __init__.py
# re-exports, so that editors and type checkers see them.
foreach(file __init__.py py.typed)
  configure_file(roadprof/${file} ${CMAKE_CURRENT_BINARY_DIR}/roadprof/${file} COPYONLY)
endforeach()
configure_file(roadprof/roadprof.pyi ${CMAKE_CURRENT_BINARY_DIR}/roadprof/_roadprof.pyi COPYONLY)
# The interpreter the module was built for: scripts/test runs the tests with it.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/interpreter "${Python3_EXECUTABLE}\n")

# `cmake --install build` puts the package where the interpreter finds
# site packages (its sysconfig platlib; Debian: /usr/local/lib/python3.11/
# dist-packages), whatever CMAKE_INSTALL_PREFIX is: that is where `import
# roadprof` looks. ROADPROF_PYTHON_INSTALL_DIR overrides it (a virtualenv,
# a user's site directory).
if(NOT ROADPROF_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_path('platlib'))"
    OUTPUT_VARIABLE ROADPROF_PYTHON_INSTALL_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(ROADPROF_PYTHON_INSTALL_DIR ${ROADPROF_PYTHON_INSTALL_DIR} CACHE PATH
      "Where cmake --install puts the Python package roadprof")
endif()
install(TARGETS roadprof_python LIBRARY DESTINATION ${ROADPROF_PYTHON_INSTALL_DIR}/roadprof)
install(FILES roadprof/__init__.py roadprof/py.typed DESTINATION ${ROADPROF_PYTHON_INSTALL_DIR}/roadprof)
install(FILES roadprof/roadprof.pyi DESTINATION ${ROADPROF_PYTHON_INSTALL_DIR}/roadprof
        RENAME _roadprof.pyi)
