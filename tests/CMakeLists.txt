find_package(GTest REQUIRED)
include(GoogleTest)

# switchdyn_test(NAME SOURCES...): a GoogleTest executable linked to the library, with the
# reference-dataset folder compiled in; each TEST becomes one CTest test.
function(switchdyn_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE switchdyn GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    SWITCHDYN_SHARED_DATASETS="${SWITCHDYN_SHARED_DATASETS}"
    SWITCHDYN_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(core)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/datasets/CMakeLists.txt)
  add_subdirectory(datasets)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/viz/CMakeLists.txt)
  add_subdirectory(viz)
endif()

# find_package(switchdyn) from a separate project against an installed copy.
add_test(NAME installed_package_consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(installed_package_consumer PROPERTIES TIMEOUT 600)

# Every installed header compiles alone against an installed copy (and nothing else of the
# source tree): none includes a header that is not installed.
add_test(NAME installed_headers_self_contained
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/installed_headers
                 -DCXX=${CMAKE_CXX_COMPILER}
                 "-DINCLUDE_DIRS=$<JOIN:$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>;$<TARGET_PROPERTY:Ceres::ceres,INTERFACE_INCLUDE_DIRECTORIES>,|>"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/check_installed_headers.cmake)
set_tests_properties(installed_headers_self_contained PROPERTIES TIMEOUT 600)

# The CLI end to end: demo, fit, infer and their error contract.
add_test(NAME cli_end_to_end
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:switchdyn_cli>
                 ${SWITCHDYN_SHARED_DATASETS} ${CMAKE_CURRENT_BINARY_DIR}/cli)
set_tests_properties(cli_end_to_end PROPERTIES TIMEOUT 600)

# Bad input through the CLI, one row per case (the table of docs/errors.md, checked against it).
add_test(NAME cli_bad_input
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input_test.sh $<TARGET_FILE:switchdyn_cli>
                 ${CMAKE_CURRENT_BINARY_DIR}/bad_input ${CMAKE_SOURCE_DIR}/docs/errors.md)
set_tests_properties(cli_bad_input PROPERTIES TIMEOUT 600)

# Keypoint-tracker files (DeepLabCut, SLEAP, anipose) read, fitted, segmented and viewed; the
# .h5 half skipped (exit 77) by a build without HDF5.
add_test(NAME cli_trackers
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/trackers_test.sh $<TARGET_FILE:switchdyn_cli>
                 ${CMAKE_CURRENT_BINARY_DIR}/trackers)
set_tests_properties(cli_trackers PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)

# docs/cli.md is regenerated from `switchdyn --help` and every `switchdyn COMMAND --help`
# (scripts/make_cli_docs.sh) and must be identical to the committed file.
add_test(NAME cli_docs
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_docs_test.sh $<TARGET_FILE:switchdyn_cli>
                 ${CMAKE_CURRENT_BINARY_DIR}/cli_docs ${CMAKE_SOURCE_DIR}/docs/cli.md)
set_tests_properties(cli_docs PROPERTIES TIMEOUT 60)

# fit --checkpoint / --resume: kill a fit mid-way, resume it, compare with an uninterrupted one.
add_test(NAME cli_kill_and_resume
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/resume_test.sh $<TARGET_FILE:switchdyn_cli>
                 ${CMAKE_CURRENT_BINARY_DIR}/resume)
set_tests_properties(cli_kill_and_resume PROPERTIES TIMEOUT 600)

# mpirun -np 2 and 3 (oversubscribed): the model equals one process's byte for byte; checkpoints
# and resume under MPI; a rank killed or failing ends every rank, nothing written. Only in a
# build with MPI (SWITCHDYN_MPI).
if(SWITCHDYN_HAVE_MPI)
  add_test(NAME cli_mpi
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/mpi_test.sh $<TARGET_FILE:switchdyn_cli> ${MPIEXEC_EXECUTABLE}
                   ${CMAKE_CURRENT_BINARY_DIR}/mpi)
  set_tests_properties(cli_mpi PROPERTIES TIMEOUT 600)
endif()

# SIGKILL at seeded moments, inside checkpoint writes too; resumed each time to the same model.
add_test(NAME cli_hard_kill
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/hard_kill_test.sh $<TARGET_FILE:switchdyn_cli>
                 ${CMAKE_CURRENT_BINARY_DIR}/hard_kill)
set_tests_properties(cli_hard_kill PROPERTIES TIMEOUT 900)

# Every shared recording, room and root-relative coordinates, 10/30/120 fps: fits at the defaults.
add_test(NAME cli_real_data_grid
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/real_data_grid_test.sh $<TARGET_FILE:switchdyn_cli>
                 ${SWITCHDYN_SHARED_DATASETS} ${CMAKE_CURRENT_BINARY_DIR}/real_data_grid)
set_tests_properties(cli_real_data_grid PROPERTIES TIMEOUT 1800 SKIP_RETURN_CODE 77)

# select, fit --restarts/--init and compare-states end to end.
add_test(NAME cli_selection
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/selection_test.sh $<TARGET_FILE:switchdyn_cli>
                 ${CMAKE_CURRENT_BINARY_DIR}/selection)
set_tests_properties(cli_selection PROPERTIES TIMEOUT 600)

# experiment on a small config: its rows, and that they are what fit + infer give.
add_test(NAME cli_experiment
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/experiment_test.sh $<TARGET_FILE:switchdyn_cli>
                 ${CMAKE_CURRENT_BINARY_DIR}/experiment)
set_tests_properties(cli_experiment PROPERTIES TIMEOUT 600)

# A folder of 500 small sequences fits and segments.
add_test(NAME cli_many_sequences
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/many_sequences_test.sh $<TARGET_FILE:switchdyn_cli>
                 ${CMAKE_CURRENT_BINARY_DIR}/many_sequences)
set_tests_properties(cli_many_sequences PROPERTIES TIMEOUT 600)

# segment --labels: scores against known labels and against the segmentation's own states.
add_test(NAME cli_segment_labels
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/labels_test.sh $<TARGET_FILE:switchdyn_cli>
                 ${CMAKE_CURRENT_BINARY_DIR}/segment_labels)
set_tests_properties(cli_segment_labels PROPERTIES TIMEOUT 600)
