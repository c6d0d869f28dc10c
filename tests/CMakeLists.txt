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

# The CLI end to end: demo, fit, infer and their error contract.
add_test(NAME cli_end_to_end
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:switchdyn_cli>
                 ${SWITCHDYN_SHARED_DATASETS} ${CMAKE_CURRENT_BINARY_DIR}/cli)
set_tests_properties(cli_end_to_end PROPERTIES TIMEOUT 600)
