add_executable(aerostack
  main.cc
  option_sets.cc
  config_command.cc
  eval_command.cc
  stats_command.cc
  train_detector_command.cc
  simulate_command.cc
)
target_link_libraries(aerostack PRIVATE aerostack_io aerostack_simulation aerostack_detector_training aerostack_evaluation CLI11::CLI11)
set_target_properties(aerostack PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# Lead's integration build (pipeline subcommands), on while the stages land.
if(AEROSTACK_WITH_PIPELINE_CLI)
  target_sources(aerostack PRIVATE pipeline_flags.cc run_report.cc detect_command.cc demo_command.cc)
  target_link_libraries(aerostack PRIVATE aerostack_pipeline)
  target_compile_definitions(aerostack PRIVATE AEROSTACK_WITH_PIPELINE_CLI=1)
endif()
