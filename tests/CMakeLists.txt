# Unit tests, one executable per module, plus shared test support.
if(CMAKE_CROSSCOMPILING)
  include(${PROJECT_SOURCE_DIR}/toolchain/gtest-from-source.cmake)
else()
  find_package(GTest REQUIRED)
endif()

add_library(prescient_test_support STATIC support/alloc_counter.cpp support/shared_data.cpp)
target_include_directories(prescient_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(prescient_test_support PUBLIC GTest::gtest)
target_compile_definitions(prescient_test_support PUBLIC
  PRESCIENT_DEFAULT_SHARED_DIR="${PRESCIENT_SHARED_DIR}")

# prescient_add_test(<name> SOURCES ... [LIBS ...] [LABELS ...] [TIMEOUT s])
# Every runtime test is built with EIGEN_RUNTIME_NO_MALLOC so Eigen itself
# asserts when a fixed-size path would allocate while allocation is disabled.
function(prescient_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE prescient::runtime prescient_test_support GTest::gtest_main ${T_LIBS})
  target_compile_definitions(${name} PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(${name} PRIVATE ${PRESCIENT_WARN_FLAGS})
  add_test(NAME ${name} COMMAND ${name})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT}
    ENVIRONMENT "PRESCIENT_SHARED_DIR=${PRESCIENT_SHARED_DIR}")
  if(T_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()

# Module test folders; each exists once its issue has landed.

foreach(module kinematics codegen collision qp ik promp blend link controller hil package udp plant docs)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt AND NOT module IN_LIST PRESCIENT_SKIP_MODULES)
    add_subdirectory(${module})
  endif()
endforeach()

# Fuzz targets and their corpus regression tests (tests/fuzz/README.md).
if(NOT "fuzz" IN_LIST PRESCIENT_SKIP_MODULES)
  add_subdirectory(fuzz)
endif()
