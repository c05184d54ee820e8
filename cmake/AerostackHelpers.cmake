# aerostack_add_library(NAME stage SOURCES a.cc b.cc DEPS lib1 lib2)
#   Declares the library target aerostack_<stage>. DEPS are public link deps
#   (other aerostack_* stages upstream, or imported targets).
function(aerostack_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_library(aerostack_${ARG_NAME} ${ARG_SOURCES})
  target_include_directories(aerostack_${ARG_NAME} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(aerostack_${ARG_NAME} PUBLIC ${ARG_DEPS})
endfunction()

# aerostack_add_test(NAME stage/foo_test SOURCES foo_test.cc DEPS aerostack_stage)
#   One executable and one ctest entry per test file, named stage/foo_test.
#   Tests run from the repository root so ../shared/data resolves.
function(aerostack_add_test)
  if(NOT AEROSTACK_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS;LABELS" ${ARGN})
  string(REPLACE "/" "_" target ${ARG_NAME})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} aerostack_test_main)
  add_test(NAME ${ARG_NAME} COMMAND ${target} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(${ARG_NAME} PROPERTIES TIMEOUT 600
                       ENVIRONMENT "AEROSTACK_SHARED=${PROJECT_SOURCE_DIR}/../shared")
  if(ARG_LABELS)
    set_tests_properties(${ARG_NAME} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()
