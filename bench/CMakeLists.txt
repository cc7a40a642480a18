# Google Benchmark programs: bench/<topic>_benchmark.cc each, built as
# bench_<topic>. Run e.g. `build/bench/bench_road`.
set(ROADPROF_BENCH_DEPS roadprof::common roadprof::io roadprof::signal roadprof::road
    roadprof::plot roadprof::vehicle roadprof::kalman roadprof::nn roadprof::train roadprof::study
    roadprof::field)
foreach(topic csv kalman long_run nn road signal train vehicle)
  add_executable(bench_${topic} ${topic}_benchmark.cc)
  target_link_libraries(bench_${topic} PRIVATE ${ROADPROF_BENCH_DEPS} benchmark::benchmark benchmark::benchmark_main)
endforeach()
# The sensor-set benchmark reads data/sensors/.
target_compile_definitions(bench_kalman PRIVATE ROADPROF_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
# A long changing-speed run file for `roadprof estimate` at scale (docs/survey.md).
add_executable(make_long_run make_long_run.cc)
target_link_libraries(make_long_run PRIVATE ${ROADPROF_BENCH_DEPS})
