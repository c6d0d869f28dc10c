# The Python module: the package switchdyn (switchdyn/__init__.py, the API and its docstrings)
# over the extension switchdyn._switchdyn (switchdyn_module.cc). Importable from the build tree
# with PYTHONPATH=build/python; installed where Debian's python3 finds it.
# NO_EXTRAS: no link-time optimisation of the glue (the library it calls is built as usual).
pybind11_add_module(_switchdyn MODULE NO_EXTRAS switchdyn_module.cc)
target_link_libraries(_switchdyn PRIVATE switchdyn_options switchdyn)
target_compile_options(_switchdyn PRIVATE -Wall -Wextra)
set(switchdyn_python_dir ${CMAKE_BINARY_DIR}/python/switchdyn)
set_target_properties(_switchdyn PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${switchdyn_python_dir})
configure_file(switchdyn/__init__.py ${switchdyn_python_dir}/__init__.py COPYONLY)

# /usr (Debian's own packages): lib/python3/dist-packages; any other prefix (/usr/local by
# default): lib/python3.X/dist-packages, both on Debian's python3 sys.path.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(switchdyn_python_default lib/python3/dist-packages)
else()
  set(switchdyn_python_default lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
endif()
set(SWITCHDYN_PYTHON_INSTALL_DIR ${switchdyn_python_default} CACHE STRING
    "Where cmake --install puts the Python package (relative to the prefix)")
install(TARGETS _switchdyn LIBRARY DESTINATION ${SWITCHDYN_PYTHON_INSTALL_DIR}/switchdyn)
install(FILES switchdyn/__init__.py DESTINATION ${SWITCHDYN_PYTHON_INSTALL_DIR}/switchdyn)

if(SWITCHDYN_BUILD_TESTS)
  # pytest (python3-pytest) against the build tree; the tests drive the CLI beside the module.
  add_test(NAME python_module
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python
                   SWITCHDYN_CLI=$<TARGET_FILE:switchdyn_cli> SWITCHDYN_SHARED_DATASETS=${SWITCHDYN_SHARED_DATASETS}
                   SWITCHDYN_TEST_TMP=${CMAKE_BINARY_DIR}/python_tests SWITCHDYN_BUILD_DIR=${CMAKE_BINARY_DIR}
                   SWITCHDYN_PYTHON_INSTALL_DIR=${SWITCHDYN_PYTHON_INSTALL_DIR} CMAKE_COMMAND=${CMAKE_COMMAND}
                   ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_module PROPERTIES TIMEOUT 900)
endif()

if(SWITCHDYN_BUILD_TESTS)
  # The benchmark script runs (one repeat) and its Python model file is the demo's; its times
  # are printed, never asserted.
  add_test(NAME python_benchmark_script
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python
                   ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/bench/python_pendulum.py --cli $<TARGET_FILE:switchdyn_cli>
                   --repeats 1)
  set_tests_properties(python_benchmark_script PROPERTIES TIMEOUT 300)
endif()
