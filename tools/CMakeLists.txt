add_executable(switchdyn_cli switchdyn_main.cc analysis_commands.cc arguments.cc state_usage.cc commands.cc data_options.cc
               experiment_command.cc)
set_target_properties(switchdyn_cli PROPERTIES OUTPUT_NAME switchdyn)
target_link_libraries(switchdyn_cli PRIVATE switchdyn)
target_compile_options(switchdyn_cli PRIVATE -Wall -Wextra)

# Visualisation commands (plot, view, export-bvh) and the progress printer.
target_sources(switchdyn_cli PRIVATE plot_command.cc view_command.cc progress.cc)

# Model selection (its figure is cairo too) and state alignment.
target_sources(switchdyn_cli PRIVATE fit_arguments.cc select_command.cc compare_states_command.cc label_report.cc)
target_link_libraries(switchdyn_cli PRIVATE switchdyn_plots)
