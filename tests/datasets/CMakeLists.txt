switchdyn_test(datasets_tests
  bvh_test.cc
  asf_amc_test.cc
  c3d_test.cc
  npy_test.cc
  preprocess_test.cc
  hide_test.cc
  motion_file_test.cc
  keypoints_test.cc)
# The keypoint tests write their SLEAP and DeepLabCut .h5 fixtures with the HDF5 C API.
if(SWITCHDYN_HAVE_HDF5)
  target_compile_definitions(datasets_tests PRIVATE SWITCHDYN_HAVE_HDF5)
  target_include_directories(datasets_tests SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(datasets_tests PRIVATE ${HDF5_LINK_LIBRARIES})
endif()

# The whole suite as one test too, so `ctest -R datasets` selects it (the discovered tests are
# named by suite, "Bvh.ZeroPoseIsTheSumOfOffsets", without the folder).
add_test(NAME datasets_tests COMMAND datasets_tests)
set_tests_properties(datasets_tests PROPERTIES LABELS datasets TIMEOUT 600)

# The readers' fuzz targets, run for a bounded time; skipped where clang's libFuzzer is missing.
add_test(NAME fuzz_readers COMMAND bash ${CMAKE_SOURCE_DIR}/fuzz/run_fuzzers.sh 10)
set_tests_properties(fuzz_readers PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 LABELS datasets
  ENVIRONMENT "SWITCHDYN_SHARED_DATASETS=${SWITCHDYN_SHARED_DATASETS};FUZZ_DIR=${CMAKE_CURRENT_BINARY_DIR}/fuzz")
