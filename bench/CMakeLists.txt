# Benchmarks: executables that print accuracy and time with their command.
add_executable(stacking_bench stacking_bench.cc)
target_link_libraries(stacking_bench PRIVATE aerostack_stacking CLI11::CLI11)
add_executable(simulation_bench simulation_bench.cc)
target_link_libraries(simulation_bench PRIVATE aerostack_simulation CLI11::CLI11)
add_executable(segmentation_bench segmentation_bench.cc)
target_link_libraries(segmentation_bench PRIVATE aerostack_detection aerostack_simulation CLI11::CLI11)
add_executable(detector_bench detector_bench.cc)
target_link_libraries(detector_bench PRIVATE aerostack_detection aerostack_io CLI11::CLI11)
