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
  if(SWITCHDYN_BUILD_TESTS)
    # A bounded run under ASan + UBSan: new inputs grow the corpus in the build folder, seeded
    # by the kept regression inputs; a finding fails the test and its input is kept beside it.
    # One input may take minutes here (a 3-state fit and five inference runs at -O2 under the
    # sanitizers, on shared cores: 2 s in a release build took 130 s), so only a hang trips
    # the per-input timeout.
    set(corpus ${CMAKE_CURRENT_BINARY_DIR}/pipeline_corpus)
    file(MAKE_DIRECTORY ${corpus})
    add_test(NAME fuzz_pipeline
             COMMAND fuzz_pipeline ${corpus} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/pipeline -max_total_time=60
                     -timeout=600 -rss_limit_mb=6144 -max_len=64 -print_final_stats=1 -close_fd_mask=3
                     -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/pipeline-)
    set_tests_properties(fuzz_pipeline PROPERTIES TIMEOUT 1200)
  endif()
endif()
