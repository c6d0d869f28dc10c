# The parsing and validation of the commands' options, in a library of its own so that the
# Python module (python/) turns its keyword arguments into the same Arguments and gets the same
# defaults and errors as the CLI; and the progress line both print.
add_library(switchdyn_options STATIC arguments.cc fit_arguments.cc data_options.cc analysis_options.cc
            progress.cc)
target_link_libraries(switchdyn_options PUBLIC switchdyn)
target_compile_options(switchdyn_options PRIVATE -Wall -Wextra)

add_executable(switchdyn_cli switchdyn_main.cc analysis_commands.cc state_usage.cc commands.cc
               experiment_command.cc)
set_target_properties(switchdyn_cli PROPERTIES OUTPUT_NAME switchdyn)
target_link_libraries(switchdyn_cli PRIVATE switchdyn_options switchdyn)
target_compile_options(switchdyn_cli PRIVATE -Wall -Wextra)

# Visualisation commands (plot, view, export-bvh).
target_sources(switchdyn_cli PRIVATE plot_command.cc view_command.cc)

# Model selection (its figure is cairo too) and state alignment.
target_sources(switchdyn_cli PRIVATE select_command.cc compare_states_command.cc label_report.cc)
target_link_libraries(switchdyn_cli PRIVATE switchdyn_plots)
