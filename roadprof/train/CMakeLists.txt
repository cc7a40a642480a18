roadprof_module(train
  SOURCES problem.cc trainer.cc summary_json.cc epoch_monitor.cc lm.cc bfgs.cc scg.cc division.cc
  DEPS roadprof::common nlohmann_json::nlohmann_json)
# LM's Cholesky solve uses OpenBLAS's LAPACK when it is installed (Debian:
# libopenblas-dev), as nn's J^T J kernels do (roadprof/nn/CMakeLists.txt).
option(ROADPROF_OPENBLAS "Use OpenBLAS for the training kernels if it is found" ON)
if(ROADPROF_OPENBLAS)
  find_library(OPENBLAS_LIBRARY NAMES openblas)
  if(OPENBLAS_LIBRARY)
    target_compile_definitions(roadprof_train PRIVATE ROADPROF_HAVE_OPENBLAS)
    target_link_libraries(roadprof_train PRIVATE ${OPENBLAS_LIBRARY})
  endif()
endif()
roadprof_test(train_test
  SOURCES test/trainer_test.cc test/lm_test.cc test/bfgs_test.cc test/scg_test.cc test/division_test.cc
    test/trainer_options_test.cc test/summary_json_test.cc
  DEPS roadprof::train)
