aerostack_add_library(NAME stacking
  SOURCES temporal_median.cc image_stack.cc streak_filter.cc stacking_options.cc kmeans.cc
          stack_manager.cc master_pose.cc stack_association.cc master_init.cc stack_view.cc
          stack_manager_impl.h
  DEPS aerostack_search_patch aerostack_motion_types aerostack_io aerostack_geometry aerostack_util
       opencv_core opencv_imgproc)

aerostack_add_test(NAME stacking/temporal_median_test SOURCES temporal_median_test.cc
  DEPS aerostack_stacking)
aerostack_add_test(NAME stacking/image_stack_test SOURCES image_stack_test.cc
  DEPS aerostack_stacking)
aerostack_add_test(NAME stacking/kmeans_test SOURCES kmeans_test.cc DEPS aerostack_stacking)
aerostack_add_test(NAME stacking/stack_manager_test SOURCES stack_manager_test.cc
  DEPS aerostack_stacking aerostack_testing)
aerostack_add_test(NAME stacking/stack_simulation_test SOURCES stack_simulation_test.cc
  DEPS aerostack_stacking aerostack_simulation aerostack_testing)
aerostack_add_test(NAME stacking/streak_filter_test SOURCES streak_filter_test.cc
  DEPS aerostack_stacking)
