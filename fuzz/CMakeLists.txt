# libFuzzer targets (clang only): configure a separate build with
#   CXX=clang++ cmake -S . -B build-fuzz -DAEROSTACK_FUZZ=ON -DAEROSTACK_BUILD_TESTS=OFF -DAEROSTACK_BUILD_BENCH=OFF
# and run e.g. build-fuzz/fuzz/fuzz_ground_truth -max_total_time=60 fuzz/corpus/ground_truth
function(aerostack_add_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

aerostack_add_fuzzer(fuzz_ground_truth fuzz_ground_truth.cc aerostack_io)
aerostack_add_fuzzer(fuzz_config fuzz_config.cc aerostack_io)
aerostack_add_fuzzer(fuzz_frame_source fuzz_frame_source.cc aerostack_io)
if(TARGET aerostack_detection)
  aerostack_add_fuzzer(fuzz_detector_model fuzz_detector_model.cc aerostack_detection)
endif()
