# Detection stage (paper Sec. 3.3): model-free segmentation and the ICF +
# Real AdaBoost vehicle detector over upright search patches, plus the shared
# post-processing. Links only the stages below it; motion/motion_types.h is a
# header-only contract.
#
# Sources: one per line, so both methods can append without conflicts.
aerostack_add_library(NAME detection
  SOURCES
    search_patch.cc
    lbp_gradient.cc
  DEPS aerostack_io aerostack_geometry aerostack_util opencv_core opencv_imgproc)

# Tests: one aerostack_add_test per file.
aerostack_add_test(NAME detection/lbp_gradient_test SOURCES lbp_gradient_test.cc DEPS aerostack_detection)
