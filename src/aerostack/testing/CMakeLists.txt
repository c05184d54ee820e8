# Test support: synthetic scenes, simulated ROIs, motion frames from ground
# truth and acceptance checks. Header-only; only tests and benchmarks link it,
# never a library or the aerostack binary.
add_library(aerostack_testing INTERFACE
  motion_acceptance.h motion_frames.h real_registration_check.h simulated_rois.h synthetic_scene.h)
target_include_directories(aerostack_testing INTERFACE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(aerostack_testing INTERFACE
  aerostack_motion aerostack_detection aerostack_registration aerostack_simulation aerostack_io
  aerostack_geometry aerostack_util opencv_core opencv_imgproc)
