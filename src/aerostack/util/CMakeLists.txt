aerostack_add_library(NAME util
  SOURCES error.cc logging.cc options.cc atomic_file.cc progress.cc stop_signal.cc timer.cc statistics.cc random.cc hungarian.cc
  DEPS fmt::fmt Threads::Threads)

if(AEROSTACK_BUILD_TESTS)
  add_library(aerostack_test_main STATIC test_main.cc test_support.cc)
  target_link_libraries(aerostack_test_main PUBLIC GTest::gtest GTest::gmock aerostack_util)
  target_include_directories(aerostack_test_main PUBLIC ${PROJECT_SOURCE_DIR}/src)
endif()

aerostack_add_test(NAME util/statistics_test SOURCES statistics_test.cc DEPS aerostack_util)
aerostack_add_test(NAME util/options_test SOURCES options_test.cc DEPS aerostack_util)
aerostack_add_test(NAME util/atomic_file_test SOURCES atomic_file_test.cc DEPS aerostack_util)
aerostack_add_test(NAME util/hungarian_test SOURCES hungarian_test.cc DEPS aerostack_util)
