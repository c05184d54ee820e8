aerostack_add_library(NAME evaluation
  SOURCES metrics.cc sequence_evaluation.cc report.cc gt_statistics.cc detection_files.cc
          experiment.cc results_store.cc results_table.cc experiment_runner.cc plot.cc
          moving_filter.cc score_sweep.cc merge_speed.cc eval_report.cc tracking_metrics.cc
          track_speed.cc frame_times.cc
  DEPS aerostack_tracking aerostack_io aerostack_geometry aerostack_util PkgConfig::TOMLPP nlohmann_json::nlohmann_json
       Threads::Threads)

aerostack_add_test(NAME evaluation/metrics_test SOURCES metrics_test.cc DEPS aerostack_evaluation)
aerostack_add_test(NAME evaluation/tracking_metrics_test SOURCES tracking_metrics_test.cc
                   DEPS aerostack_evaluation)
aerostack_add_test(NAME evaluation/track_speed_test SOURCES track_speed_test.cc
                   DEPS aerostack_evaluation)
aerostack_add_test(NAME evaluation/frame_times_test SOURCES frame_times_test.cc
                   DEPS aerostack_evaluation)
aerostack_add_test(NAME evaluation/table2_golden_test SOURCES table2_golden_test.cc
                   DEPS aerostack_evaluation)
aerostack_add_test(NAME evaluation/sequence_evaluation_test SOURCES sequence_evaluation_test.cc
                   DEPS aerostack_evaluation)
aerostack_add_test(NAME evaluation/gt_statistics_test SOURCES gt_statistics_test.cc
                   DEPS aerostack_evaluation)
aerostack_add_test(NAME evaluation/moving_filter_test SOURCES moving_filter_test.cc
                   DEPS aerostack_evaluation)
aerostack_add_test(NAME evaluation/score_sweep_test SOURCES score_sweep_test.cc
                   DEPS aerostack_evaluation)
aerostack_add_test(NAME evaluation/merge_speed_test SOURCES merge_speed_test.cc
                   DEPS aerostack_evaluation)
aerostack_add_test(NAME evaluation/experiment_test SOURCES experiment_test.cc
                   DEPS aerostack_evaluation)
aerostack_add_test(NAME evaluation/results_table_test SOURCES results_table_test.cc
                   DEPS aerostack_evaluation)
aerostack_add_test(NAME evaluation/plot_test SOURCES plot_test.cc DEPS aerostack_evaluation)
aerostack_add_test(NAME evaluation/report_test SOURCES report_test.cc DEPS aerostack_evaluation)

# Runs the `aerostack` binary (defined in src/aerostack/cli) end to end.
aerostack_add_test(NAME evaluation/eval_command_test SOURCES eval_command_test.cc
                   DEPS aerostack_evaluation)
if(AEROSTACK_BUILD_TESTS)
  target_compile_definitions(evaluation_eval_command_test
                             PRIVATE AEROSTACK_BINARY="$<TARGET_FILE:aerostack>")
  add_dependencies(evaluation_eval_command_test aerostack)
endif()
