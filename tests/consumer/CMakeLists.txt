# A tiny downstream project: finds the installed switchdyn package and, through its umbrella
# header alone, reads, fits, infers, segments, saves and reloads.
cmake_minimum_required(VERSION 3.16)
project(switchdyn_consumer LANGUAGES CXX)
find_package(switchdyn 0.1 REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE switchdyn::switchdyn)
