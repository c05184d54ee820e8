add_executable(aerostack
  main.cc
  input_parameters.cc
  option_sets.cc
  pipeline_flags.cc
  run_report.cc
  config_command.cc
  demo_command.cc
  detect_command.cc
  eval_command.cc
  experiment_command.cc
  simulate_command.cc
  stats_command.cc
  track_command.cc
  train_detector_command.cc
  command_registry.h
  option_sets.h
  pipeline_flags.h
  run_report.h
)
target_link_libraries(aerostack PRIVATE
  aerostack_pipeline aerostack_evaluation aerostack_simulation aerostack_detector_training
  aerostack_io CLI11::CLI11)
set_target_properties(aerostack PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# End-to-end tests of the binary (bad input, round trips, SIGINT).
aerostack_add_test(NAME cli/cli_test SOURCES cli_test.cc DEPS aerostack_util aerostack_tracking opencv_imgcodecs opencv_videoio)
if(AEROSTACK_BUILD_TESTS)
  set_property(TEST cli/cli_test APPEND PROPERTY ENVIRONMENT "AEROSTACK_BINARY=$<TARGET_FILE:aerostack>")
  set_property(TEST cli/cli_test APPEND PROPERTY ENVIRONMENT "AEROSTACK_CONFIGS_DIR=${PROJECT_SOURCE_DIR}/configs")
  add_dependencies(cli_cli_test aerostack)
endif()
