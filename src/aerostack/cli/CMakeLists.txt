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
