# A program that uses an installed aerostack:
#   cmake -S examples/cpp -B build-example -DCMAKE_PREFIX_PATH=/path/to/prefix
#   cmake --build build-example && build-example/detect_video video.mp4
cmake_minimum_required(VERSION 3.25)
project(aerostack_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(aerostack CONFIG REQUIRED)
add_executable(detect_video detect_video.cc)
target_link_libraries(detect_video PRIVATE aerostack::aerostack)
