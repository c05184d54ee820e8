# Benchmarks: executables that print accuracy and time with their command.
add_executable(segmentation_bench segmentation_bench.cc)
target_link_libraries(segmentation_bench PRIVATE aerostack_detection aerostack_simulation CLI11::CLI11)
