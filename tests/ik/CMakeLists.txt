prescient_add_test(ik_test SOURCES ik_test.cpp)
# Per-tick instruction counts under callgrind (toolchain/callgrind-ticks.sh);
# needs the client-request header of Debian's valgrind package.
if(NOT CMAKE_CROSSCOMPILING)
  find_path(PRESCIENT_VALGRIND_INCLUDE_DIR valgrind/callgrind.h)
  if(PRESCIENT_VALGRIND_INCLUDE_DIR)
    add_executable(ik_tick_instructions ik_tick_instructions.cpp)
    target_include_directories(ik_tick_instructions PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PRESCIENT_VALGRIND_INCLUDE_DIR})
    target_compile_options(ik_tick_instructions PRIVATE ${PRESCIENT_WARN_FLAGS})
    target_link_libraries(ik_tick_instructions PRIVATE prescient::runtime)
    # Bounded work per tick: over 200 ticks of the reaching motion no IK tick
    # executes more than 1.5x the median tick's instructions (measured 1.008).
    add_test(NAME ik_tick_instructions_bounded
      COMMAND bash ${PROJECT_SOURCE_DIR}/toolchain/callgrind-ticks.sh --build ${CMAKE_BINARY_DIR} --ratio-below 1.5 ik 200)
    set_tests_properties(ik_tick_instructions_bounded PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 3)
  endif()
endif()
# The same tests on the second generated robot, iCubGenova03 (issue 14).
prescient_add_test(ik_genova03_test SOURCES ik_test.cpp)
target_compile_definitions(ik_genova03_test PRIVATE PRESCIENT_TEST_ROBOT_GENOVA03)
