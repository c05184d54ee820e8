cmake_minimum_required(VERSION 3.25)
project(aerostack VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AEROSTACK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AEROSTACK_BUILD_TESTS "Build the unit tests" ON)
option(AEROSTACK_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(AEROSTACK_NATIVE "Tune for the build machine (-march=native)" OFF)
option(AEROSTACK_FUZZ "Build libFuzzer targets (needs clang)" OFF)
# Off by default in sanitizer and fuzz builds: an instrumented extension does
# not load into an uninstrumented interpreter.
if(AEROSTACK_SANITIZE OR AEROSTACK_FUZZ)
  set(aerostack_python_default OFF)
else()
  set(aerostack_python_default ON)
endif()
option(AEROSTACK_PYTHON "Build the Python module aerostack (needs pybind11 and numpy)"
       ${aerostack_python_default})

add_compile_options(-Wall -Wextra -Wpedantic)
if(AEROSTACK_PYTHON)
  # The static libraries also link into the Python extension, a shared
  # object. -fno-semantic-interposition keeps the inlining a non-PIC build
  # gets (no exported symbol is meant to be interposed).
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()
if(AEROSTACK_NATIVE)
  add_compile_options(-march=native)
else()
  # x86-64-v2 (SSE4.2) is on every laptop-class CPU of the last decade; the
  # hot loops (temporal median, channel features) autovectorise with it.
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
    add_compile_options(-msse4.2 -mpopcnt)
  endif()
endif()
if(AEROSTACK_FUZZ)
  # Coverage instrumentation for every library; the fuzz targets add
  # -fsanitize=fuzzer at link time (fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(AEROSTACK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio video calib3d features2d)
find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(fmt REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

if(AEROSTACK_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

include(cmake/AerostackHelpers.cmake)

# Stages, upstream first. Each folder is one library target that links only
# the stages above it (see the layer table in README.md).
add_subdirectory(src/aerostack/util)
add_subdirectory(src/aerostack/geometry)
add_subdirectory(src/aerostack/io)
foreach(stage simulation registration motion detection stacking tracking evaluation pipeline)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/aerostack/${stage}/CMakeLists.txt)
    add_subdirectory(src/aerostack/${stage})
  endif()
endforeach()
add_subdirectory(src/aerostack/testing)  # test support, linked by tests and benchmarks only
add_subdirectory(src/aerostack/cli)
if(AEROSTACK_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
# Install rules, the CMake package (find_package(aerostack)) and the tests
# that build examples/cpp against an installed tree.
include(cmake/AerostackInstall.cmake)
if(AEROSTACK_PYTHON)
  add_subdirectory(python)
endif()
if(AEROSTACK_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
aerostack_add_install_test()
