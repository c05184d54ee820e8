aerostack_add_library(NAME tracking
  SOURCES kalman.cc tracker.cc track_file.cc track_drawing.cc
  DEPS aerostack_io aerostack_geometry aerostack_util opencv_core opencv_imgproc)

aerostack_add_test(NAME tracking/kalman_test SOURCES kalman_test.cc DEPS aerostack_tracking)
aerostack_add_test(NAME tracking/tracker_test SOURCES tracker_test.cc DEPS aerostack_tracking)
aerostack_add_test(NAME tracking/track_file_test SOURCES track_file_test.cc
                   DEPS aerostack_tracking)
