roadprof_module(nn
  SOURCES delays.cc mlp.cc model_file.cc narx.cc narx_closed_problem.cc narx_problem.cc narx_trainer.cc run_data.cc scaling.cc
  DEPS roadprof::common roadprof::io roadprof::train roadprof::vehicle nlohmann_json::nlohmann_json)
# The J^T J products of training (narx_problem.h) use OpenBLAS's dgemm when
# it is installed (Debian: libopenblas-dev): its kernels are picked at run
# time for the CPU, where Eigen's are fixed at compile time (SSE2 unless
# ROADPROF_NATIVE). Without it Eigen's GEMM is used; results agree to round-off.
option(ROADPROF_OPENBLAS "Use OpenBLAS for the training kernels if it is found" ON)
if(ROADPROF_OPENBLAS)
  find_path(OPENBLAS_INCLUDE_DIR openblas_config.h
            PATH_SUFFIXES openblas-pthread openblas openblas-openmp openblas-serial)
  find_library(OPENBLAS_LIBRARY NAMES openblas)
  if(OPENBLAS_INCLUDE_DIR AND OPENBLAS_LIBRARY)
    message(STATUS "roadprof nn: OpenBLAS ${OPENBLAS_LIBRARY} (headers ${OPENBLAS_INCLUDE_DIR})")
    target_include_directories(roadprof_nn PRIVATE ${OPENBLAS_INCLUDE_DIR})
    target_compile_definitions(roadprof_nn PRIVATE ROADPROF_HAVE_OPENBLAS)
    target_link_libraries(roadprof_nn PRIVATE ${OPENBLAS_LIBRARY})
  else()
    message(STATUS "roadprof nn: OpenBLAS not found, training kernels use Eigen")
  endif()
endif()
roadprof_test(nn_test CLI
  SOURCES test/mlp_test.cc test/narx_test.cc test/narx_problem_test.cc test/narx_trainer_test.cc test/nn_cli_test.cc test/run_data_test.cc

  DEPS roadprof::nn roadprof::io)
# Its own executable: it interposes malloc to count allocations.
roadprof_test(nn_alloc_test
  SOURCES test/alloc_test.cc
  DEPS roadprof::nn)
