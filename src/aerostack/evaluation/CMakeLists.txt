aerostack_add_library(NAME evaluation
  SOURCES hungarian.cc metrics.cc sequence_evaluation.cc
  DEPS aerostack_io aerostack_geometry aerostack_util)

aerostack_add_test(NAME evaluation/hungarian_test SOURCES hungarian_test.cc DEPS aerostack_evaluation)
aerostack_add_test(NAME evaluation/metrics_test SOURCES metrics_test.cc DEPS aerostack_evaluation)
aerostack_add_test(NAME evaluation/table2_golden_test SOURCES table2_golden_test.cc
                   DEPS aerostack_evaluation)
aerostack_add_test(NAME evaluation/sequence_evaluation_test SOURCES sequence_evaluation_test.cc
                   DEPS aerostack_evaluation)
