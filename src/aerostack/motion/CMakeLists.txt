# Motion vectors and clusters (motion_types.h): the contract between motion
# detection and the stages that read its output (detection, stacking).
aerostack_add_interface(NAME motion_types HEADERS motion_types.h DEPS aerostack_geometry opencv_core)

aerostack_add_library(NAME motion
  SOURCES motion_options.cc clustering.cc motion_detector.cc motion_output.cc
  DEPS aerostack_motion_types aerostack_registration aerostack_io aerostack_geometry aerostack_util opencv_core
       opencv_imgproc opencv_imgcodecs)

aerostack_add_test(NAME motion/clustering_test SOURCES clustering_test.cc DEPS aerostack_motion)
aerostack_add_test(NAME motion/motion_detector_test SOURCES motion_detector_test.cc
  DEPS aerostack_motion aerostack_testing)
aerostack_add_test(NAME motion/motion_output_test SOURCES motion_output_test.cc
  DEPS aerostack_motion)
aerostack_add_test(NAME motion/motion_acceptance_test SOURCES motion_acceptance_test.cc
  DEPS aerostack_motion aerostack_testing LABELS slow)
