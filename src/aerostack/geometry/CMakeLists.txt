aerostack_add_library(NAME geometry SOURCES box.cc homography.cc pixel_convention.cc ground_speed.h DEPS aerostack_util opencv_core)
aerostack_add_test(NAME geometry/box_test SOURCES box_test.cc DEPS aerostack_geometry)
