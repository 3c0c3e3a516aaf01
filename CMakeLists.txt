cmake_minimum_required(VERSION 3.16)
project(prescient VERSION 0.1.0 LANGUAGES C CXX)

# ---------------------------------------------------------------------------
# Options
#   PRESCIENT_HOST_TOOLS  code generator and HIL tools (need urdfdom); off when
#                         cross-compiling the runtime for the robot.
#   PRESCIENT_TESTS       unit tests (GoogleTest).
#   PRESCIENT_BENCHMARKS  the benchmarks of bench/ (never run by ctest; built
#                         with the tests, whose fixtures they use).
#   PRESCIENT_SANITIZE    AddressSanitizer + UndefinedBehaviorSanitizer on
#                         everything (-fno-sanitize-recover: UB aborts).
#   PRESCIENT_FUZZ        the fuzz targets of tests/fuzz as libFuzzer binaries
#                         (clang only; implies the sanitizers). Without it the
#                         same targets build with a main that replays files.
#   PRESCIENT_SHARED_DIR  the shared data folder (robots, demos, QP set); tests
#                         that need it skip themselves when it is absent.
#   PRESCIENT_HOST_DATASETS_DIR  without the host tools (the aarch64 build of
#                         toolchain/cross-test.sh): a host build's datasets
#                         folder (<build>/datasets, `prescient-hil datasets`).
#                         When set, the replay libraries are built for the
#                         target too and the replayed controller test
#                         (controller_test) reads them there: qemu-user sees
#                         the host's file system.
# ---------------------------------------------------------------------------
option(PRESCIENT_HOST_TOOLS "Build host tools (codegen, hil)" ON)
option(PRESCIENT_TESTS "Build unit tests" ON)
option(PRESCIENT_BENCHMARKS "Build benchmarks" ON)
option(PRESCIENT_SANITIZE "Build with ASan + UBSan" OFF)
option(PRESCIENT_FUZZ "Build the fuzz targets with libFuzzer (clang)" OFF)
get_filename_component(_prescient_default_shared "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)
set(PRESCIENT_SHARED_DIR "${_prescient_default_shared}" CACHE PATH "Path to the shared data folder")
# Developer convenience: leave modules out of a build (e.g. "qp;promp") while
# another module is being worked on in the same tree. Empty in CI.
set(PRESCIENT_SKIP_MODULES "" CACHE STRING "Modules (src/, tests/, hil/, codegen/ parts) to leave out")
set(PRESCIENT_HOST_DATASETS_DIR "" CACHE PATH "Without the host tools: a host build's datasets folder, for the replayed controller test")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Sanitizers: every target of the build, the runtime included.
if(PRESCIENT_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PRESCIENT_FUZZ needs clang (libFuzzer), e.g. -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14")
endif()
if(PRESCIENT_SANITIZE OR PRESCIENT_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # Not part of gcc's -fsanitize=undefined (it is of clang's): double -> int overflow.
    add_compile_options(-fsanitize=float-cast-overflow)
  endif()
endif()
if(PRESCIENT_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage for libFuzzer in every library
endif()

# Flags every runtime translation unit gets: firmware rules.
set(PRESCIENT_RUNTIME_FLAGS -fno-exceptions -fno-rtti -Wall -Wextra -Werror -fstack-usage)
set(PRESCIENT_WARN_FLAGS -Wall -Wextra)

# ---------------------------------------------------------------------------
# The runtime library: prescient::runtime
# ---------------------------------------------------------------------------
add_library(prescient_runtime STATIC)
add_library(prescient::runtime ALIAS prescient_runtime)
set_target_properties(prescient_runtime PROPERTIES EXPORT_NAME runtime OUTPUT_NAME prescient_runtime)
target_include_directories(prescient_runtime PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(prescient_runtime PUBLIC Eigen3::Eigen)
target_compile_features(prescient_runtime PUBLIC cxx_std_17)
target_compile_options(prescient_runtime PRIVATE ${PRESCIENT_RUNTIME_FLAGS})
add_subdirectory(src)

# ---------------------------------------------------------------------------
# Host tools
# ---------------------------------------------------------------------------
if(PRESCIENT_HOST_TOOLS)
  add_subdirectory(host)
  add_subdirectory(codegen)
  add_subdirectory(hil)
elseif(PRESCIENT_TESTS AND PRESCIENT_HOST_DATASETS_DIR)
  # The libraries the replayed controller test needs (host/, hil/ common,
  # datasets and replay), no tools; the datasets are the host build's.
  if(NOT EXISTS ${PRESCIENT_HOST_DATASETS_DIR}/manifest.csv)
    message(FATAL_ERROR "PRESCIENT_HOST_DATASETS_DIR=${PRESCIENT_HOST_DATASETS_DIR} has no manifest.csv "
                        "(build the host's `datasets` target first)")
  endif()
  add_subdirectory(host)
  add_subdirectory(hil)
endif()

# ---------------------------------------------------------------------------
# Tests and benchmarks
# ---------------------------------------------------------------------------
if(PRESCIENT_TESTS)
  enable_testing()
  add_subdirectory(tests)
  if(PRESCIENT_BENCHMARKS)
    add_subdirectory(bench)
  endif()
endif()

# ---------------------------------------------------------------------------
# Install + exported CMake package: find_package(prescient) -> prescient::runtime
#   <prefix>/include/prescient/...              public headers, and the generated
#                                               tables (<prescient/icub_nancy01/robot.hpp>)
#   <prefix>/<libdir>/libprescient_runtime.a
#   <prefix>/<libdir>/cmake/prescient/          prescientConfig.cmake + targets
#   <prefix>/<libdir>/pkgconfig/prescient.pc    the same for pkg-config users
#   <prefix>/bin/prescient-codegen              the generator (host tools only)
#   <prefix>/share/prescient/codegen/           its tables (robot/*.tsv) and the
#                                               ProMP spec format with an example
#   <prefix>/share/doc/prescient/LICENSE
# tests/package proves a downstream project can use it.
# ---------------------------------------------------------------------------
install(TARGETS prescient_runtime EXPORT prescientTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/prescient DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The generated tables (generated/prescient/<name>/) next to the public headers.
if(EXISTS ${PROJECT_SOURCE_DIR}/generated/prescient)
  install(DIRECTORY generated/prescient DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
    FILES_MATCHING PATTERN "*.hpp")
endif()
install(EXPORT prescientTargets NAMESPACE prescient::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/prescient)

# A static library's private link dependencies are still the consumer's to
# link, so the package config must find every package the runtime links.
set(_prescient_config_deps "find_dependency(Eigen3 3.3 NO_MODULE)\n")
get_target_property(_prescient_runtime_libs prescient_runtime LINK_LIBRARIES)
foreach(_pkg_target fcl ccd octomap)
  if(_pkg_target IN_LIST _prescient_runtime_libs)
    string(APPEND _prescient_config_deps "find_dependency(${_pkg_target})\n")
  endif()
endforeach()
file(WRITE ${PROJECT_BINARY_DIR}/prescientConfig.cmake.in
"@PACKAGE_INIT@\ninclude(CMakeFindDependencyMacro)\n${_prescient_config_deps}include(\"\${CMAKE_CURRENT_LIST_DIR}/prescientTargets.cmake\")\ncheck_required_components(prescient)\n")
configure_package_config_file(${PROJECT_BINARY_DIR}/prescientConfig.cmake.in
  ${PROJECT_BINARY_DIR}/prescientConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/prescient)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/prescientConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/prescientConfig.cmake ${PROJECT_BINARY_DIR}/prescientConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/prescient)

# pkg-config: relocatable (the prefix is found from the .pc file's own place, so
# `cmake --install --prefix X` works). FCL is linked by name and not Required:
# Debian's fcl.pc adds -std=c++11 to the Cflags, which would override C++17.
set(_pc_up "")
string(REPLACE "/" ";" _pc_parts "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
foreach(_part IN LISTS _pc_parts)
  string(APPEND _pc_up "/..")
endforeach()
set(_pc_fcl_cflags "")
find_package(fcl QUIET)  # src/collision's imported target is not visible here
if(TARGET fcl)
  get_target_property(_fcl_includes fcl INTERFACE_INCLUDE_DIRECTORIES)
  foreach(_dir IN LISTS _fcl_includes)
    if(_dir AND NOT _dir STREQUAL "/usr/include")
      string(APPEND _pc_fcl_cflags " -I${_dir}")
    endif()
  endforeach()
endif()
file(WRITE ${PROJECT_BINARY_DIR}/prescient.pc
"prefix=\${pcfiledir}${_pc_up}
libdir=\${prefix}/${CMAKE_INSTALL_LIBDIR}
includedir=\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}

Name: prescient
Description: ProMP-predicted whole-body teleoperation runtime (C++17, no heap after init)
Version: ${PROJECT_VERSION}
Requires: eigen3 ccd octomap libsodium
Libs: -L\${libdir} -lprescient_runtime -lfcl
Cflags: -I\${includedir}${_pc_fcl_cflags}
")
install(FILES ${PROJECT_BINARY_DIR}/prescient.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})

# The generator and what it reads, for making the tables of another robot
# (README: "Your own robot"). The defaults compiled into prescient-codegen point
# at the source tree; an installed one is given the installed tables.
if(TARGET prescient-codegen)
  install(TARGETS prescient-codegen RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY codegen/robot/ DESTINATION ${CMAKE_INSTALL_DATADIR}/prescient/codegen/robot
    FILES_MATCHING PATTERN "*.tsv")
  install(FILES codegen/promp/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/prescient/codegen/promp)
  install(DIRECTORY codegen/promp/specs DESTINATION ${CMAKE_INSTALL_DATADIR}/prescient/codegen/promp)
endif()
