cmake_minimum_required(VERSION 3.16)
project(switchdyn VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SWITCHDYN_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SWITCHDYN_WITH_HDF5 "Read HDF5 tracker files (SLEAP, DeepLabCut .h5) when the HDF5 C library is found" ON)
option(SWITCHDYN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The Python module (python/): AUTO builds it where pybind11 (pybind11-dev) and the interpreter's
# headers (python3-dev) are found, ON requires them, OFF skips it. Not under the sanitizers (an
# instrumented module would need libasan preloaded into python3).
set(SWITCHDYN_PYTHON AUTO CACHE STRING "Build the Python module: AUTO, ON or OFF")
# Debian's interpreter, whose numpy and pytest are python3-numpy and python3-pytest (not
# whichever python3 comes first on PATH).
if(EXISTS /usr/bin/python3)
  set(SWITCHDYN_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the module is built for")
else()
  set(SWITCHDYN_PYTHON_EXECUTABLE "" CACHE FILEPATH "Python interpreter the module is built for")
endif()
set(SWITCHDYN_SHARED_DATASETS "${CMAKE_CURRENT_SOURCE_DIR}/../shared/datasets"
    CACHE PATH "Folder of the reference datasets (read-only, outside the repository)")

option(SWITCHDYN_FUZZ "Build the whole-pipeline libFuzzer target (clang++ only; implies the sanitizers)" OFF)

if(SWITCHDYN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SWITCHDYN_FUZZ needs clang++ (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
  set(SWITCHDYN_SANITIZE ON)
endif()
if(SWITCHDYN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Ceres REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
# nlohmann's JSON (Debian: nlohmann-json3-dev) writes metrics.json and label_scores.json; header
# only, and used by no installed header, so the installed package does not depend on it.
find_package(nlohmann_json 3.2 REQUIRED)
# cairo draws the figures of `switchdyn plot` (PNG and SVG); Debian: libcairo2-dev.
find_package(PkgConfig REQUIRED)
pkg_check_modules(Cairo REQUIRED IMPORTED_TARGET cairo)

set(switchdyn_build_python OFF)
if(SWITCHDYN_PYTHON STREQUAL "ON" OR (SWITCHDYN_PYTHON STREQUAL "AUTO" AND NOT SWITCHDYN_SANITIZE))
  if(SWITCHDYN_PYTHON_EXECUTABLE)
    set(Python3_EXECUTABLE ${SWITCHDYN_PYTHON_EXECUTABLE})
  endif()
  if(SWITCHDYN_PYTHON STREQUAL "ON")
    find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
    find_package(pybind11 CONFIG REQUIRED)
  else()
    find_package(Python3 QUIET COMPONENTS Interpreter Development.Module)
    if(Python3_FOUND)
      find_package(pybind11 CONFIG QUIET)
    endif()
  endif()
  if(Python3_FOUND AND pybind11_FOUND)
    set(switchdyn_build_python ON)
    # The module links the static library into a shared object.
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    message(STATUS "switchdyn: building the Python module for ${Python3_EXECUTABLE} (pybind11 ${pybind11_VERSION})")
  else()
    message(STATUS "switchdyn: pybind11 (pybind11-dev) or python3-dev not found; the Python module is not built")
  endif()
elseif(SWITCHDYN_PYTHON STREQUAL "AUTO")
  message(STATUS "switchdyn: the Python module is not built under SWITCHDYN_SANITIZE (-DSWITCHDYN_PYTHON=ON forces it)")
elseif(NOT SWITCHDYN_PYTHON STREQUAL "OFF")
  message(FATAL_ERROR "SWITCHDYN_PYTHON: expected AUTO, ON or OFF, got '${SWITCHDYN_PYTHON}'")
endif()

# One library: datasets/ reads and writes data, ceres_model/ holds parameter blocks and
# cost functors, solvers/ drives fitting, inference and prediction.
add_library(switchdyn)
add_library(switchdyn::switchdyn ALIAS switchdyn)
target_compile_features(switchdyn PUBLIC cxx_std_17)
target_compile_options(switchdyn PRIVATE -Wall -Wextra)
target_include_directories(switchdyn PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>
  $<INSTALL_INTERFACE:include/switchdyn>)
target_link_libraries(switchdyn PUBLIC Ceres::ceres Eigen3::Eigen $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
target_compile_definitions(switchdyn PRIVATE SWITCHDYN_VERSION="${PROJECT_VERSION}")

# HDF5 (Debian: libhdf5-dev) reads SLEAP analysis files and DeepLabCut's .h5 tables; without it
# those files are an error that says so and everything else works.
set(SWITCHDYN_HAVE_HDF5 OFF)
if(SWITCHDYN_WITH_HDF5)
  # pkg-config's hdf5.pc (Debian: the serial library); plain paths, so that the exported
  # targets of the installed package need no imported target of ours.
  pkg_check_modules(HDF5 hdf5)
  if(HDF5_FOUND)
    set(SWITCHDYN_HAVE_HDF5 ON)
    target_compile_definitions(switchdyn PRIVATE SWITCHDYN_HAVE_HDF5)
    target_include_directories(switchdyn SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
    target_link_libraries(switchdyn PRIVATE ${HDF5_LINK_LIBRARIES})
  endif()
endif()
message(STATUS "switchdyn: HDF5 tracker files ${SWITCHDYN_HAVE_HDF5}")

# MPI (Debian: libopenmpi-dev, openmpi-bin) shares a fit's per-sequence solves over the ranks of
# `mpirun -np N switchdyn fit`: AUTO uses it where found, ON requires it, OFF builds without it
# (`switchdyn --version` says which; under mpirun such a build refuses to start N copies).
set(SWITCHDYN_MPI AUTO CACHE STRING "Share fits over MPI ranks: AUTO, ON or OFF")
# The C API through the C++ compiler (this project enables only CXX); not the deprecated C++ bindings.
set(MPI_CXX_SKIP_MPICXX ON)
set(SWITCHDYN_HAVE_MPI OFF)
if(SWITCHDYN_MPI STREQUAL "ON")
  find_package(MPI REQUIRED COMPONENTS CXX)
  set(SWITCHDYN_HAVE_MPI ON)
elseif(SWITCHDYN_MPI STREQUAL "AUTO")
  find_package(MPI QUIET COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(SWITCHDYN_HAVE_MPI ON)
  endif()
elseif(NOT SWITCHDYN_MPI STREQUAL "OFF")
  message(FATAL_ERROR "SWITCHDYN_MPI: expected AUTO, ON or OFF, got '${SWITCHDYN_MPI}'")
endif()
message(STATUS "switchdyn: MPI fits (mpirun -np N switchdyn fit) ${SWITCHDYN_HAVE_MPI}")

add_subdirectory(datasets)
add_subdirectory(ceres_model)
add_subdirectory(solvers)
add_subdirectory(plots)
add_subdirectory(tools)
add_subdirectory(bench)
if(SWITCHDYN_BUILD_TESTS)
  enable_testing()  # before fuzz/, which registers the fuzz_pipeline test in a fuzz build
endif()
if(SWITCHDYN_BUILD_TESTS OR SWITCHDYN_FUZZ)
  add_subdirectory(fuzz)
endif()

if(SWITCHDYN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# After enable_testing(): the module's pytest suite is a CTest test.
if(switchdyn_build_python)
  add_subdirectory(python)
endif()

# Installed library with a CMake package config: find_package(switchdyn) then link
# switchdyn::switchdyn and include <switchdyn/switchdyn.h> (docs/api.md).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
# The public API: the umbrella header and exactly the headers it includes, directly or not;
# every other header is internal and not installed. The test installed_headers_self_contained
# keeps the list exact: it compiles each installed header alone against an installed copy (an
# include of a header left out fails) and fails on an installed header the umbrella does not reach.
set(switchdyn_public_headers
  ceres_model/model_config.h
  ceres_model/parameters.h
  datasets/errors.h
  datasets/hide.h
  datasets/keypoints.h
  datasets/motion_file.h
  datasets/preprocess.h
  datasets/sequence.h
  solvers/evaluate/metrics.h
  solvers/infer/inference.h
  solvers/infer/predict.h
  solvers/infer/segment.h
  solvers/model/model.h
  solvers/model/model_io.h
  solvers/model/normalization.h
  solvers/model/state_layer.h
  solvers/train/fit.h
  solvers/train/initialization_method.h
  solvers/variational/elbo_terms.h
  solvers/variational/state_posterior_family.h)
install(FILES include/switchdyn/switchdyn.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/switchdyn)
foreach(header ${switchdyn_public_headers})
  get_filename_component(dir ${header} DIRECTORY)
  install(FILES ${header} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/switchdyn/${dir})
endforeach()
install(TARGETS switchdyn EXPORT switchdynTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS switchdyn_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT switchdynTargets NAMESPACE switchdyn::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/switchdyn)
configure_package_config_file(cmake/switchdynConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/switchdynConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/switchdyn)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/switchdynConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/switchdynConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/switchdynConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/switchdyn)
