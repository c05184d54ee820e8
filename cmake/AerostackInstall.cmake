# Install rules and the CMake package of aerostack.
#
#   cmake --install build --prefix P
#
# installs
#   P/bin/aerostack                             the command
#   P/include/aerostack/<stage>/*.h             public headers
#   P/lib/libaerostack_<stage>.a                one library per stage
#   P/lib/cmake/aerostack/                      find_package(aerostack CONFIG)
#   P/share/aerostack/vehicle_detector.model    the shipped detector model
# and, with AEROSTACK_PYTHON, the Python module (python/CMakeLists.txt).
#
# A consumer writes
#   find_package(aerostack CONFIG REQUIRED)
#   target_link_libraries(app PRIVATE aerostack::aerostack)
# aerostack::aerostack links every stage; each stage is also exported on its
# own (aerostack::pipeline, aerostack::io, ...).
#
# The model is looked up at run time relative to the binary that holds the
# code, then in the configured prefix (DefaultDetectorModelPath() in
# detection/detector_model.h), so the build tree gets the same
# share/aerostack layout as an installed tree. Programs built against a tree
# installed elsewhere (--prefix, or moved) set AEROSTACK_DATA_DIR (the CMake
# package sets the CMake variable AEROSTACK_DATA_DIR to it).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(AEROSTACK_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/aerostack)
set(AEROSTACK_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/aerostack)

# Last place DefaultDetectorModelPath() looks: where `cmake --install`
# without --prefix puts the model (for programs linked against the package).
set_property(SOURCE ${PROJECT_SOURCE_DIR}/src/aerostack/detection/detector_model.cc
             DIRECTORY ${PROJECT_SOURCE_DIR}/src/aerostack/detection APPEND PROPERTY
             COMPILE_DEFINITIONS AEROSTACK_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/aerostack")
configure_file(${PROJECT_SOURCE_DIR}/models/vehicle_detector.model
               ${PROJECT_BINARY_DIR}/${AEROSTACK_INSTALL_DATADIR}/vehicle_detector.model COPYONLY)

# Every library target defined under src/aerostack except test support.
function(aerostack_collect_libraries dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  set(found)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    if(type MATCHES "^(STATIC|SHARED|INTERFACE)_LIBRARY$" AND t MATCHES "^aerostack_"
       AND NOT t MATCHES "test")
      list(APPEND found ${t})
    endif()
  endforeach()
  foreach(sub IN LISTS subdirs)
    aerostack_collect_libraries(${sub} sub_found)
    list(APPEND found ${sub_found})
  endforeach()
  set(${out} ${found} PARENT_SCOPE)
endfunction()

set(AEROSTACK_STAGE_LIBRARIES)
foreach(stage util geometry io simulation registration motion detection stacking evaluation
              pipeline tracking)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/aerostack/${stage}/CMakeLists.txt)
    aerostack_collect_libraries(${PROJECT_SOURCE_DIR}/src/aerostack/${stage} libs)
    list(APPEND AEROSTACK_STAGE_LIBRARIES ${libs})
  endif()
endforeach()
list(REMOVE_DUPLICATES AEROSTACK_STAGE_LIBRARIES)

# The stages add ${PROJECT_SOURCE_DIR}/src to their include path; an
# installed tree has it under include/.
foreach(lib IN LISTS AEROSTACK_STAGE_LIBRARIES)
  get_target_property(dirs ${lib} INTERFACE_INCLUDE_DIRECTORIES)
  set(wrapped)
  if(dirs)
    foreach(d IN LISTS dirs)
      if(d MATCHES "^\\$<")
        list(APPEND wrapped "${d}")
      else()
        list(APPEND wrapped "$<BUILD_INTERFACE:${d}>")
      endif()
    endforeach()
  endif()
  list(APPEND wrapped "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
  list(REMOVE_DUPLICATES wrapped)
  set_target_properties(${lib} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${wrapped}")
  string(REGEX REPLACE "^aerostack_" "" export_name ${lib})
  set_target_properties(${lib} PROPERTIES EXPORT_NAME ${export_name})
endforeach()

# The umbrella target: aerostack::aerostack links every stage.
add_library(aerostack_all INTERFACE)
target_link_libraries(aerostack_all INTERFACE ${AEROSTACK_STAGE_LIBRARIES})
set_target_properties(aerostack_all PROPERTIES EXPORT_NAME aerostack)
add_library(aerostack::aerostack ALIAS aerostack_all)

install(TARGETS aerostack RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ${AEROSTACK_STAGE_LIBRARIES} aerostack_all EXPORT aerostackTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT aerostackTargets NAMESPACE aerostack:: DESTINATION ${AEROSTACK_INSTALL_CMAKEDIR})

# Public headers: every stage's *.h except test support and the command.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/aerostack/
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/aerostack
        FILES_MATCHING PATTERN "*.h"
        PATTERN "cli" EXCLUDE
        PATTERN "testing" EXCLUDE
        PATTERN "test_support.h" EXCLUDE
        PATTERN "*_test.h" EXCLUDE)
install(FILES ${PROJECT_SOURCE_DIR}/models/vehicle_detector.model
              ${PROJECT_SOURCE_DIR}/models/README.md
        DESTINATION ${AEROSTACK_INSTALL_DATADIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/aerostackConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/aerostackConfig.cmake
                              INSTALL_DESTINATION ${AEROSTACK_INSTALL_CMAKEDIR}
                              PATH_VARS AEROSTACK_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/aerostackConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/aerostackConfig.cmake
              ${PROJECT_BINARY_DIR}/aerostackConfigVersion.cmake
        DESTINATION ${AEROSTACK_INSTALL_CMAKEDIR})

# install/package_test: installs into a temporary prefix, moves it (the
# tree must not depend on where it was built or installed), builds
# examples/cpp against it and compares the installed command, the example
# and the installed Python module with the build tree's command on a
# simulated clip (cmake/install_test.sh). Called at the end of the top-level
# CMakeLists.txt, once the Python interpreter is known.
function(aerostack_add_install_test)
  # Instrumented libraries need the sanitizer's flags in the example too.
  if(NOT AEROSTACK_BUILD_TESTS OR AEROSTACK_SANITIZE OR AEROSTACK_FUZZ)
    return()
  endif()
  set(python "")
  if(AEROSTACK_PYTHON)
    set(python ${Python_EXECUTABLE})
  endif()
  add_test(NAME install/package_test
           COMMAND bash ${PROJECT_SOURCE_DIR}/cmake/install_test.sh
                   ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} $<TARGET_FILE:aerostack> ${python}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(install/package_test PROPERTIES TIMEOUT 900)
  if(CMAKE_CXX_COMPILER_LAUNCHER)
    set_property(TEST install/package_test APPEND PROPERTY ENVIRONMENT
                 "CMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}")
  endif()
endfunction()
