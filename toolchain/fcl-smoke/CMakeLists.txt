# Proves an arm64 sysroot from prepare-arm64-sysroot.sh is usable: find_package(fcl)
# resolves inside it (with ccd, octomap and Eigen3 as FCL's dependencies), a
# program links against the arm64 libfcl, and runs under qemu-aarch64 with the
# right answer. Built by `toolchain/cross-test.sh --fcl-smoke`; also builds natively.
cmake_minimum_required(VERSION 3.16)
project(prescient_fcl_smoke LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(fcl REQUIRED)
add_executable(fcl_smoke main.cpp)
target_link_libraries(fcl_smoke PRIVATE fcl)

enable_testing()
add_test(NAME fcl_capsule_distance COMMAND fcl_smoke)
