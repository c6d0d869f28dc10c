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
