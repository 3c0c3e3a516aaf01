# GoogleTest for a cross build: there is no target-architecture GTest package,
# so build it from the sources Debian's libgtest-dev ships (/usr/src/googletest)
# with the cross compiler, and give the targets the names find_package(GTest)
# would (GTest::gtest, GTest::gtest_main, GTest::gmock, GTest::gmock_main).
# Included by tests/CMakeLists.txt when CMAKE_CROSSCOMPILING.
set(PRESCIENT_GTEST_SOURCE_DIR /usr/src/googletest CACHE PATH "GoogleTest sources (libgtest-dev)")
if(NOT EXISTS ${PRESCIENT_GTEST_SOURCE_DIR}/CMakeLists.txt)
  message(FATAL_ERROR "GoogleTest sources not found at ${PRESCIENT_GTEST_SOURCE_DIR} "
    "(install libgtest-dev, or set PRESCIENT_GTEST_SOURCE_DIR)")
endif()
set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
set(BUILD_GMOCK ON CACHE BOOL "" FORCE)
# EXCLUDE_FROM_ALL: only the libraries some test links are built.
add_subdirectory(${PRESCIENT_GTEST_SOURCE_DIR} ${PROJECT_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
foreach(_prescient_gtest_lib gtest gtest_main gmock gmock_main)
  if(TARGET ${_prescient_gtest_lib} AND NOT TARGET GTest::${_prescient_gtest_lib})
    add_library(GTest::${_prescient_gtest_lib} ALIAS ${_prescient_gtest_lib})
  endif()
endforeach()
