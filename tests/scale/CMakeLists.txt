# The scale sweep (issue 15): a benchmark, never run by ctest, not built by
# default (24 engine instantiations: slow to compile):
#   cmake --build build --target bench_scale && ./build/tests/scale/bench_scale
if(PRESCIENT_HOST_TOOLS AND NOT CMAKE_CROSSCOMPILING)
  add_executable(bench_scale EXCLUDE_FROM_ALL bench_scale.cpp)
  target_include_directories(bench_scale PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(bench_scale PRIVATE ${PRESCIENT_WARN_FLAGS})
  target_link_libraries(bench_scale PRIVATE prescient::runtime)
endif()
