# Detection stage (paper Sec. 3.3): model-free segmentation and the ICF +
# Real AdaBoost vehicle detector over upright search patches, plus the shared
# post-processing. Links only the stages below it and the contracts it shares
# with motion (aerostack_motion_types) and stacking (aerostack_search_patch).
#
# The upright search patch (search_patch.h), which stacking fills and
# detection searches: a target of its own, so stacking need not link detection.
aerostack_add_library(NAME search_patch SOURCES search_patch.cc
  DEPS aerostack_geometry aerostack_util opencv_core)

# Sources: one per line, so both methods can append without conflicts.
aerostack_add_library(NAME detection
  SOURCES
    object_detector.h
    lbp_gradient.cc
    roi_patch.cc
    segmentation.cc
    postprocess.cc
  DEPS aerostack_search_patch aerostack_motion_types aerostack_io aerostack_geometry aerostack_util
       opencv_core opencv_imgproc)

# Tests: one aerostack_add_test per file.
aerostack_add_test(NAME detection/roi_patch_test SOURCES roi_patch_test.cc DEPS aerostack_detection)
aerostack_add_test(NAME detection/lbp_gradient_test SOURCES lbp_gradient_test.cc DEPS aerostack_detection)
aerostack_add_test(NAME detection/segmentation_test SOURCES segmentation_test.cc DEPS aerostack_detection)
aerostack_add_test(NAME detection/postprocess_test SOURCES postprocess_test.cc DEPS aerostack_detection)
# Needs the simulator (test-only dependency; the library does not link it).
aerostack_add_test(NAME detection/segmentation_sim_test SOURCES segmentation_sim_test.cc
                   DEPS aerostack_detection aerostack_simulation aerostack_testing)

# --- Vehicle detector: ICF channels + Real AdaBoost (METHOD.md item 5) ---
target_sources(aerostack_detection PRIVATE
  channel_features.cc
  adaboost.cc
  detector_model.cc
  vehicle_detector.cc)
target_link_libraries(aerostack_detection PUBLIC TBB::tbb fmt::fmt)
# The default model ships in <repo>/models (DefaultDetectorModelPath()).
set_property(SOURCE detector_model.cc APPEND PROPERTY COMPILE_DEFINITIONS
             AEROSTACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
aerostack_add_test(NAME detection/channel_features_test SOURCES channel_features_test.cc DEPS aerostack_detection)
aerostack_add_test(NAME detection/adaboost_test SOURCES adaboost_test.cc DEPS aerostack_detection)
aerostack_add_test(NAME detection/detector_model_test SOURCES detector_model_test.cc DEPS aerostack_detection)
aerostack_add_test(NAME detection/vehicle_detector_test SOURCES vehicle_detector_test.cc DEPS aerostack_detection)
# Detector training (sample extraction, mining, held-out evaluation); used by
# `aerostack train-detector`, kept out of the detection library itself.
aerostack_add_library(NAME detector_training
  SOURCES detector_training.cc training_augmentation.cc
  DEPS aerostack_detection aerostack_simulation aerostack_io opencv_imgcodecs)
aerostack_add_test(NAME detection/detector_training_test SOURCES detector_training_test.cc DEPS aerostack_detector_training)
aerostack_add_test(NAME detection/training_augmentation_test SOURCES training_augmentation_test.cc DEPS aerostack_detector_training)
aerostack_add_test(NAME detection/shipped_model_slow_test SOURCES shipped_model_slow_test.cc
  DEPS aerostack_detector_training LABELS slow)
