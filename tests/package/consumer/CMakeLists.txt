# A downstream project of prescient, as a user of the installed package writes it.
cmake_minimum_required(VERSION 3.16)
project(prescient_consumer LANGUAGES CXX)

find_package(prescient REQUIRED)

# The test passes the prefix it installed into: the package must come from
# there, not from a build tree or another installation.
if(PRESCIENT_EXPECTED_PREFIX)
  get_filename_component(_found "${prescient_DIR}" REALPATH)
  get_filename_component(_expected "${PRESCIENT_EXPECTED_PREFIX}" REALPATH)
  string(FIND "${_found}/" "${_expected}/" _at)
  if(NOT _at EQUAL 0)
    message(FATAL_ERROR "prescient found at ${prescient_DIR}, not under ${PRESCIENT_EXPECTED_PREFIX}")
  endif()
endif()
if(NOT TARGET prescient::runtime)
  message(FATAL_ERROR "find_package(prescient) did not define prescient::runtime")
endif()

add_executable(consumer main.cpp)
# One translation unit per installed generated header (written by the test),
# so each one is proven self-contained and consumable from the install tree.
if(CONSUMER_EXTRA_SOURCES_DIR)
  file(GLOB _extra CONFIGURE_DEPENDS ${CONSUMER_EXTRA_SOURCES_DIR}/*.cpp)
  target_sources(consumer PRIVATE ${_extra})
endif()
target_link_libraries(consumer PRIVATE prescient::runtime)
target_compile_features(consumer PRIVATE cxx_std_17)
