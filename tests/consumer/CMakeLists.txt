# A tiny downstream project: finds the installed switchdyn package and, through its umbrella
# header alone, reads, fits, infers, segments, saves and reloads.
cmake_minimum_required(VERSION 3.16)
project(switchdyn_consumer LANGUAGES CXX)
find_package(switchdyn 0.1 REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE switchdyn::switchdyn)

# The embedding example of docs/api.md (its C++ block), built but not run, so that it cannot
# drift from the API.
if(API_DOC)
  file(READ ${API_DOC} doc)
  string(FIND "${doc}" "```cpp\n" begin)
  if(begin EQUAL -1)
    message(FATAL_ERROR "${API_DOC}: no ```cpp block")
  endif()
  math(EXPR begin "${begin} + 7")
  string(SUBSTRING "${doc}" ${begin} -1 example)
  string(FIND "${example}" "```" end)
  string(SUBSTRING "${example}" 0 ${end} example)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/api_example.cc "${example}")
  add_executable(api_example ${CMAKE_CURRENT_BINARY_DIR}/api_example.cc)
  target_link_libraries(api_example PRIVATE switchdyn::switchdyn)
endif()
