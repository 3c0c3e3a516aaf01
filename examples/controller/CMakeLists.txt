# The controller on the installed package:
#   cmake -S examples/controller -B build-example -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build build-example && ./build-example/controller_example
# (ctest example_controller_test does this on a fresh install of the build tree.)
cmake_minimum_required(VERSION 3.16)
project(prescient_controller_example LANGUAGES CXX)

find_package(prescient REQUIRED)

add_executable(controller_example main.cpp)
target_link_libraries(controller_example PRIVATE prescient::runtime)
target_compile_features(controller_example PRIVATE cxx_std_17)
