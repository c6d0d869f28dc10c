# Benchmarks: the end-to-end workload table (switchdyn_bench) and Google Benchmark
# micro-benchmarks of the hot cost functions (switchdyn_micro_bench).
add_library(switchdyn_bench_workloads STATIC workloads.cc)
target_link_libraries(switchdyn_bench_workloads PUBLIC switchdyn)
target_compile_options(switchdyn_bench_workloads PRIVATE -Wall -Wextra)

add_executable(switchdyn_bench switchdyn_bench.cc)
target_link_libraries(switchdyn_bench PRIVATE switchdyn_bench_workloads)
target_compile_options(switchdyn_bench PRIVATE -Wall -Wextra)
target_compile_definitions(switchdyn_bench PRIVATE SWITCHDYN_SHARED_DATASETS="${SWITCHDYN_SHARED_DATASETS}")

find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(switchdyn_micro_bench micro_costs.cc)
  target_link_libraries(switchdyn_micro_bench PRIVATE switchdyn_bench_workloads benchmark::benchmark)
  target_compile_options(switchdyn_micro_bench PRIVATE -Wall -Wextra)
  target_compile_definitions(switchdyn_micro_bench PRIVATE SWITCHDYN_SHARED_DATASETS="${SWITCHDYN_SHARED_DATASETS}")
else()
  message(STATUS "Google Benchmark not found: switchdyn_micro_bench is not built (apt install libbenchmark-dev)")
endif()

# Does `select` find the true number of states of simulated data? (docs/model_selection.md)
add_executable(switchdyn_selection_check selection_check.cc)
target_link_libraries(switchdyn_selection_check PRIVATE switchdyn)
target_compile_options(switchdyn_selection_check PRIVATE -Wall -Wextra)
