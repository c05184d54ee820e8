aerostack_add_library(NAME registration
  SOURCES registration_options.cc corner_detector.cc homography_estimator.cc side_by_side.cc
          track_manager.cc
  DEPS aerostack_io aerostack_geometry aerostack_util opencv_core opencv_imgproc opencv_video
       opencv_calib3d)

aerostack_add_test(NAME registration/corner_detector_test SOURCES corner_detector_test.cc
  DEPS aerostack_registration)
aerostack_add_test(NAME registration/homography_estimator_test SOURCES homography_estimator_test.cc
  DEPS aerostack_registration)
aerostack_add_test(NAME registration/track_manager_test SOURCES track_manager_test.cc
  DEPS aerostack_registration aerostack_testing)
aerostack_add_test(NAME registration/real_registration_test SOURCES real_registration_test.cc
  DEPS aerostack_registration aerostack_testing)
aerostack_add_test(NAME registration/real_registration_slow_test
  SOURCES real_registration_slow_test.cc DEPS aerostack_registration aerostack_testing LABELS slow)
aerostack_add_test(NAME registration/side_by_side_test SOURCES side_by_side_test.cc
  DEPS aerostack_registration)
