# The parsing and validation of the commands' options, in a library of its own so that the
# Python module (python/) turns its keyword arguments into the same Arguments and gets the same
# defaults and errors as the CLI; and the progress line both print.
add_library(switchdyn_options STATIC arguments.cc fit_arguments.cc data_options.cc analysis_options.cc
            progress.cc)
target_link_libraries(switchdyn_options PUBLIC switchdyn)
target_compile_options(switchdyn_options PRIVATE -Wall -Wextra)

# The subcommands as a library (run_command in cli.h), so that the whole-pipeline fuzz target and
# property test run them in-process; the switchdyn executable is main() around it.
add_library(switchdyn_commands STATIC cli.cc analysis_commands.cc state_usage.cc commands.cc experiment_command.cc
            experiment_config.cc experiment_report.cc forecast_experiment.cc)
target_link_libraries(switchdyn_commands PUBLIC switchdyn_options switchdyn)
target_compile_options(switchdyn_commands PRIVATE -Wall -Wextra)

# Visualisation commands (plot, view, export-bvh).
target_sources(switchdyn_commands PRIVATE plot_command.cc view_command.cc)

# Model selection (its figure is cairo too) and state alignment.
target_sources(switchdyn_commands PRIVATE select_command.cc compare_states_command.cc label_report.cc)
target_link_libraries(switchdyn_commands PRIVATE switchdyn_plots)

add_executable(switchdyn_cli switchdyn_main.cc)
set_target_properties(switchdyn_cli PROPERTIES OUTPUT_NAME switchdyn)
target_link_libraries(switchdyn_cli PRIVATE switchdyn_commands)
if(SWITCHDYN_HAVE_MPI)
  target_link_libraries(switchdyn_cli PRIVATE switchdyn_mpi)
  target_compile_definitions(switchdyn_cli PRIVATE SWITCHDYN_HAVE_MPI)
endif()
target_compile_options(switchdyn_cli PRIVATE -Wall -Wextra)
