# Benchmarks, apart from the tests (never run by ctest): one Google Benchmark
# program per module, bench_<module>.cpp, and the scale sweep (scale/, several
# translation units and generated robots). Run: ./build/bench/bench_<module>;
# commands and current numbers in docs/BENCHMARKS.md. They time the tests'
# motions and fixtures (tests/<module>/*.hpp, tests/support/,
# prescient_test_support), which stay with the tests and are included or
# linked from there, so bench/ is built with the tests (PRESCIENT_TESTS and
# PRESCIENT_BENCHMARKS). A module in PRESCIENT_SKIP_MODULES leaves its
# benchmark out too.
find_package(benchmark REQUIRED)
foreach(module controller ik kinematics link promp qp scale)
  set(_bench_${module} OFF)
  if(NOT module IN_LIST PRESCIENT_SKIP_MODULES)
    set(_bench_${module} ON)
  endif()
endforeach()

# The whole controller tick over the replayed Multiple Tasks test motions, per
# stage (tests/controller/replay_ticks.hpp), and the cold tick: caches evicted
# before each tick's receive (issue 15).
if(_bench_controller AND PRESCIENT_HOST_TOOLS AND NOT CMAKE_CROSSCOMPILING)
  foreach(_bench bench_controller bench_cold_tick)
    add_executable(${_bench} ${_bench}.cpp)
    target_include_directories(${_bench} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    target_compile_options(${_bench} PRIVATE ${PRESCIENT_WARN_FLAGS})
    target_link_libraries(${_bench} PRIVATE prescient::runtime prescient_hil_replay benchmark::benchmark)
    target_compile_definitions(${_bench} PRIVATE PRESCIENT_DATASETS_DIR="${CMAKE_BINARY_DIR}/datasets")
    add_dependencies(${_bench} datasets)
  endforeach()
endif()

# The machine's own stalls, seen by a loop of clock reads (issue 15; x86-64 host only).
if(PRESCIENT_HOST_TOOLS AND NOT CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_executable(stall_probe stall_probe.cpp)
  target_compile_options(stall_probe PRIVATE ${PRESCIENT_WARN_FLAGS})
endif()

# The IK tick on the reaching motion (tests/ik/reaching_motion.hpp).
if(_bench_ik AND NOT CMAKE_CROSSCOMPILING)
  add_executable(bench_ik bench_ik.cpp)
  target_include_directories(bench_ik PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(bench_ik PRIVATE ${PRESCIENT_WARN_FLAGS})
  target_link_libraries(bench_ik PRIVATE prescient::runtime benchmark::benchmark)
endif()

# Frame poses and Jacobians against KDL (the kinematics tests' oracle library,
# host only: tests/kinematics/CMakeLists.txt).
if(_bench_kinematics AND TARGET prescient_kdl_oracle)
  add_executable(bench_kinematics bench_kinematics.cpp)
  target_link_libraries(bench_kinematics PRIVATE prescient::runtime benchmark::benchmark PkgConfig::KDL_ORACLE)
  target_compile_definitions(bench_kinematics PRIVATE PRESCIENT_DEFAULT_SHARED="${PRESCIENT_SHARED_DIR}")
endif()

if(_bench_link)
  add_executable(bench_link bench_link.cpp)
  target_link_libraries(bench_link PRIVATE prescient::runtime benchmark::benchmark)
  target_compile_options(bench_link PRIVATE ${PRESCIENT_WARN_FLAGS})
endif()

# The ProMP engine on a synthetic primitive set (tests/promp/synthetic.hpp).
if(_bench_promp)
  add_executable(bench_promp bench_promp.cpp)
  target_include_directories(bench_promp PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(bench_promp PRIVATE prescient::runtime benchmark::benchmark)
endif()

# The IK-shaped QP (tests/qp/ik_shaped_qp.hpp), allocations counted by the
# tests' support library.
if(_bench_qp)
  add_executable(bench_qp bench_qp.cpp)
  target_include_directories(bench_qp PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(bench_qp PRIVATE prescient::runtime prescient_test_support benchmark::benchmark)
  # --dump (the IK's QP sequence of the replayed motions) needs the replay and the sequence writer.
  if(TARGET prescient_qp_host AND TARGET prescient_hil_replay AND NOT CMAKE_CROSSCOMPILING)
    target_link_libraries(bench_qp PRIVATE prescient_qp_host prescient_hil_replay)
    target_compile_definitions(bench_qp PRIVATE PRESCIENT_QP_DUMP PRESCIENT_DATASETS_DIR="${CMAKE_BINARY_DIR}/datasets")
    add_dependencies(bench_qp datasets)
  endif()
endif()

# The scale sweep (issue 15), not built by default.
if(_bench_scale)
  add_subdirectory(scale)
endif()
