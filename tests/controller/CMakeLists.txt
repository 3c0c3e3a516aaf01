# Runtime-only: transitions and the jitter buffer (also on the target).
prescient_add_test(transition_test SOURCES transition_test.cpp)
# Runtime-only (also on the target): every status enum's toString().
prescient_add_test(status_names_test SOURCES status_names_test.cpp)
prescient_add_test(benefit_gate_test SOURCES benefit_gate_test.cpp)
# The controller tick on the committed Multiple Tasks tables, driven by a test
# motion of the datasets generated at build time. Also on the target: the
# cross build (toolchain/cross-test.sh) builds the replay library for it and
# reads the host build's datasets (PRESCIENT_HOST_DATASETS_DIR).
if(TARGET prescient_hil_replay)
  # The target's floating point (its libm) differs in the last bits: from tick
  # 760 on an active-set choice of the IK goes the other way and the stream
  # moves by up to 1.6e-3 rad, so the target has its own golden stream.
  set(_golden_suffix "")
  if(CMAKE_CROSSCOMPILING)
    set(_golden_suffix "_${CMAKE_SYSTEM_PROCESSOR}")
  endif()
  prescient_add_test(controller_test SOURCES controller_test.cpp LIBS prescient_hil_replay)
  if(TARGET datasets)
    add_dependencies(controller_test datasets)
  endif()
  target_compile_definitions(controller_test PRIVATE
    PRESCIENT_DATASETS_DIR="${PRESCIENT_DATASETS_DIR}"
    PRESCIENT_GOLDEN="${PROJECT_SOURCE_DIR}/tests/golden/controller_bottle_table_00${_golden_suffix}.csv")
endif()
# Runtime-only (also on the target): the shipped configuration and iCubGenova03
# driven by a synthetic delayed operator.
prescient_add_test(controller_robots_test SOURCES controller_robots_test.cpp)
# The controller on iCubGenova03 (issue 14): a replayed Multiple Tasks motion
# through the second generated robot's configuration.
if(PRESCIENT_HOST_TOOLS AND NOT CMAKE_CROSSCOMPILING)
  prescient_add_test(genova03_controller_test SOURCES genova03_controller_test.cpp LIBS prescient_hil_replay)
  add_dependencies(genova03_controller_test datasets)
  target_compile_definitions(genova03_controller_test PRIVATE PRESCIENT_DATASETS_DIR="${CMAKE_BINARY_DIR}/datasets")
endif()
# The whole controller tick over the replayed Multiple Tasks test motions: the
# callgrind driver of toolchain/callgrind-ticks.sh (its per-stage time
# benchmark is bench/bench_controller.cpp).
if(PRESCIENT_HOST_TOOLS AND NOT CMAKE_CROSSCOMPILING)
  find_path(PRESCIENT_VALGRIND_INCLUDE_DIR valgrind/callgrind.h)
  if(PRESCIENT_VALGRIND_INCLUDE_DIR)
    add_executable(controller_tick_instructions controller_tick_instructions.cpp)
    target_include_directories(controller_tick_instructions PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PRESCIENT_VALGRIND_INCLUDE_DIR})
    target_compile_options(controller_tick_instructions PRIVATE ${PRESCIENT_WARN_FLAGS})
    target_link_libraries(controller_tick_instructions PRIVATE prescient::runtime prescient_hil_replay)
    target_compile_definitions(controller_tick_instructions PRIVATE PRESCIENT_DATASETS_DIR="${CMAKE_BINARY_DIR}/datasets")
    add_dependencies(controller_tick_instructions datasets)
    # Bounded work per tick (issue 15): over Multiple Tasks test motions 9 and
    # 10 no controller tick executes 2x the median tick's instructions. Motion
    # 10 holds the worst tick of all 41 motions (tick 133, the onset's two
    # pushes; current counts in docs/BENCHMARKS.md, "Instructions per tick").
    # The full sweep, `toolchain/callgrind-ticks.sh controller`, takes ~10 min, this ~16 s.
    add_test(NAME controller_tick_instructions_bounded
      COMMAND bash ${PROJECT_SOURCE_DIR}/toolchain/callgrind-ticks.sh --build ${CMAKE_BINARY_DIR} --ratio-below 2.0 controller 2 9)
    set_tests_properties(controller_tick_instructions_bounded PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 3)
  endif()
endif()
# Fault injection on the tick (issue 13): clock jumps, delay spikes, silence
# and bursts, floods, extreme values, forged time stamps, randomised faults.
if(PRESCIENT_HOST_TOOLS AND NOT CMAKE_CROSSCOMPILING)
  prescient_add_test(fault_injection_test SOURCES fault_injection_test.cpp LIBS prescient_hil_replay)
  add_dependencies(fault_injection_test datasets)
  target_compile_definitions(fault_injection_test PRIVATE PRESCIENT_DATASETS_DIR="${CMAKE_BINARY_DIR}/datasets")
endif()
# The UDP robot loop's warm step (issue 15): a tick run ahead on the saved
# controller bytes, then restored, leaves the real ticks bit-identical.
if(PRESCIENT_HOST_TOOLS AND NOT CMAKE_CROSSCOMPILING)
  prescient_add_test(dry_tick_test SOURCES dry_tick_test.cpp LIBS prescient_hil_replay)
  add_dependencies(dry_tick_test datasets)
  target_compile_definitions(dry_tick_test PRIVATE PRESCIENT_DATASETS_DIR="${CMAKE_BINARY_DIR}/datasets")
endif()
# One controller configuration, runtime only (also on the target, under qemu):
# its object sizes against the 512 KiB budget; toolchain/footprint.sh reports
# its sections and stack frames.
add_executable(controller_footprint controller_footprint.cpp)
target_link_libraries(controller_footprint PRIVATE prescient::runtime)
target_compile_options(controller_footprint PRIVATE ${PRESCIENT_RUNTIME_FLAGS})
add_test(NAME controller_footprint COMMAND controller_footprint)
set_tests_properties(controller_footprint PROPERTIES TIMEOUT 60)
