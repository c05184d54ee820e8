aerostack_add_library(NAME motion
  SOURCES motion_options.cc clustering.cc motion_detector.cc motion_output.cc
  DEPS aerostack_registration aerostack_io aerostack_geometry aerostack_util opencv_core
       opencv_imgproc opencv_imgcodecs)

aerostack_add_test(NAME motion/clustering_test SOURCES clustering_test.cc DEPS aerostack_motion)
aerostack_add_test(NAME motion/motion_detector_test SOURCES motion_detector_test.cc
  DEPS aerostack_motion)
aerostack_add_test(NAME motion/motion_output_test SOURCES motion_output_test.cc
  DEPS aerostack_motion)
aerostack_add_test(NAME motion/motion_acceptance_test SOURCES motion_acceptance_test.cc
  DEPS aerostack_motion aerostack_simulation LABELS slow)
