# The whole-pipeline case decoder and checker (pipeline_case.h), for the property test and the
# libFuzzer target. The readers' targets are built by run_fuzzers.sh from their few sources.
add_library(switchdyn_pipeline_case STATIC pipeline_case.cc)
target_link_libraries(switchdyn_pipeline_case PUBLIC switchdyn_commands)
target_compile_options(switchdyn_pipeline_case PRIVATE -Wall -Wextra)

# -DSWITCHDYN_FUZZ=ON with clang++: the libFuzzer target, every source instrumented for coverage
# (fuzz/run_fuzzers.sh pipeline configures such a build in its own folder).
if(SWITCHDYN_FUZZ)
  add_executable(fuzz_pipeline fuzz_pipeline.cc)
  target_link_libraries(fuzz_pipeline PRIVATE switchdyn_pipeline_case)
  target_link_options(fuzz_pipeline PRIVATE -fsanitize=fuzzer)
endif()
