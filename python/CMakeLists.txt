# The Python module `aerostack` (pybind11): the package python/aerostack/
# (pure-Python wrappers, type stubs) around the extension aerostack._core,
# laid out in build/python/aerostack/ so that PYTHONPATH=build/python imports
# it, and installed into PREFIX/lib/python3/dist-packages/aerostack/.
set(PYBIND11_FINDPYTHON ON)
# numpy, pytest and cv2 come from Debian packages (scripts/setup.sh), which
# belong to the system interpreter, also when another python3 is first in PATH.
if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the module")
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

set(AEROSTACK_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages CACHE STRING
    "Where `cmake --install` puts the Python package, relative to the prefix")
set(package_dir ${PROJECT_BINARY_DIR}/python/aerostack)

# The command's option handling (AllOptions, the named pipeline flags, the
# simulated scene's GSD and frame rate) is compiled in, so the module accepts
# exactly what `aerostack detect` accepts.
pybind11_add_module(aerostack_python MODULE NO_EXTRAS
  module.cc
  ${PROJECT_SOURCE_DIR}/src/aerostack/cli/input_parameters.cc
  ${PROJECT_SOURCE_DIR}/src/aerostack/cli/option_sets.cc
  ${PROJECT_SOURCE_DIR}/src/aerostack/cli/pipeline_flags.cc
  ${PROJECT_SOURCE_DIR}/src/aerostack/cli/run_report.cc)
target_link_libraries(aerostack_python PRIVATE aerostack::aerostack CLI11::CLI11)
set_target_properties(aerostack_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${package_dir})

set(package_files __init__.py __init__.pyi _core.pyi py.typed)
foreach(f IN LISTS package_files)
  configure_file(aerostack/${f} ${package_dir}/${f} COPYONLY)
endforeach()

install(TARGETS aerostack_python LIBRARY DESTINATION ${AEROSTACK_PYTHON_INSTALL_DIR}/aerostack)
list(TRANSFORM package_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/aerostack/)
install(FILES ${package_files} DESTINATION ${AEROSTACK_PYTHON_INSTALL_DIR}/aerostack)

# python/<file>_test: one ctest entry per pytest file.
if(AEROSTACK_BUILD_TESTS)
  foreach(name pipeline_test detect_test errors_test)
    add_test(NAME python/${name}
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/tests/${name}.py
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python/${name} PROPERTIES TIMEOUT 600 ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;AEROSTACK_BINARY=$<TARGET_FILE:aerostack>;AEROSTACK_SHARED=${PROJECT_SOURCE_DIR}/../shared")
  endforeach()
endif()
