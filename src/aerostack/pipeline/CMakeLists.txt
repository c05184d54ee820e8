aerostack_add_library(NAME pipeline
  SOURCES baseline_diff.cc frame_tracker.cc gsd_estimate.cc pipeline.cc read_ahead.cc runner.cc
          stage_overlap.cc uncovered_motion.cc working_scale.cc
  DEPS aerostack_tracking aerostack_stacking aerostack_detection aerostack_motion aerostack_io opencv_videoio
       Threads::Threads)

aerostack_add_test(NAME pipeline/pipeline_test SOURCES pipeline_test.cc
  DEPS aerostack_pipeline aerostack_simulation aerostack_evaluation)
aerostack_add_test(NAME pipeline/stage_overlap_test SOURCES stage_overlap_test.cc
  DEPS aerostack_pipeline aerostack_simulation)
aerostack_add_test(NAME pipeline/uncovered_motion_test SOURCES uncovered_motion_test.cc
  DEPS aerostack_pipeline)
aerostack_add_test(NAME pipeline/baseline_diff_test SOURCES baseline_diff_test.cc
  DEPS aerostack_pipeline)
aerostack_add_test(NAME pipeline/fault_recovery_test SOURCES fault_recovery_test.cc
  DEPS aerostack_pipeline aerostack_simulation aerostack_evaluation LABELS slow)
aerostack_add_test(NAME pipeline/working_scale_test SOURCES working_scale_test.cc
  DEPS aerostack_pipeline aerostack_simulation aerostack_evaluation)
aerostack_add_test(NAME pipeline/gsd_estimate_test SOURCES gsd_estimate_test.cc
  DEPS aerostack_pipeline aerostack_simulation)
aerostack_add_test(NAME pipeline/damaged_video_test SOURCES damaged_video_test.cc
  DEPS aerostack_pipeline aerostack_simulation)
