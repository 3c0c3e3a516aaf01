# Toolchain and packaging tests.
#
# platform_test: runs on every build, host and target (under qemu-aarch64 when
#   cross-compiling): the binary really runs on the architecture it was built
#   for, ctest's environment (PRESCIENT_SHARED_DIR) reaches it, the counting
#   allocator works there, and the runtime links and answers.
prescient_add_test(platform_test SOURCES platform_test.cpp TIMEOUT 120)
target_compile_definitions(platform_test PRIVATE
  PRESCIENT_EXPECTED_VERSION="${PROJECT_VERSION}"
  PRESCIENT_EXPECTED_MACHINE="${CMAKE_SYSTEM_PROCESSOR}")
set_property(TEST platform_test APPEND PROPERTY ENVIRONMENT "PRESCIENT_PLATFORM_UNDER_CTEST=1")

# stack_usage_check: the runtime's per-function stack use, from this build's
#   -fstack-usage files (toolchain/stack-usage.sh): fails on any unbounded
#   ('dynamic') frame or one above 16384 bytes. Runs on the build host for the
#   host and the aarch64 builds alike.
# stack_usage_selftest: that script against fabricated .su files, so the check
#   is known to fail when it should.
find_program(PRESCIENT_BASH bash)
add_test(NAME stack_usage_check
  COMMAND ${PRESCIENT_BASH} ${PROJECT_SOURCE_DIR}/toolchain/stack-usage.sh ${PROJECT_BINARY_DIR})
add_test(NAME stack_usage_selftest
  COMMAND ${PRESCIENT_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/stack_usage_selftest.sh
    ${PROJECT_SOURCE_DIR}/toolchain/stack-usage.sh)
set_tests_properties(stack_usage_check stack_usage_selftest PROPERTIES TIMEOUT 60 LABELS toolchain)

# package_consumer_test: `cmake --install` this build tree into a prefix inside
#   the build folder, then configure, build and run a downstream project that
#   does find_package(prescient) and links prescient::runtime. Host builds only:
#   the consumer is built with the host compiler and must run here.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME package_consumer_test
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DPROJECT_SOURCE=${PROJECT_SOURCE_DIR}
      -DCONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_consumer
      -DCONFIG=$<CONFIG>
      -DGENERATOR=${CMAKE_GENERATOR}
      -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
      -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
      -DEXPECTED_VERSION=${PROJECT_VERSION}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
  set_tests_properties(package_consumer_test PROPERTIES TIMEOUT 300 LABELS package)
endif()

# Tests of the installed package (run_installed.cmake), host builds only, each on
# its own fresh install of this build tree:
#   example_controller_test  examples/controller (the controller driven by packets) via find_package
#   package_pkgconfig_test   one TU built with `pkg-config --cflags --libs prescient`
#   package_codegen_test     the installed prescient-codegen + tables regenerate icub_nancy01
if(NOT CMAKE_CROSSCOMPILING)
  foreach(mode example pkgconfig codegen)
    if(mode STREQUAL "example")
      set(_name example_controller_test)
    else()
      set(_name package_${mode}_test)
    endif()
    if(mode STREQUAL "codegen" AND NOT PRESCIENT_HOST_TOOLS)
      continue()
    endif()
    add_test(NAME ${_name}
      COMMAND ${CMAKE_COMMAND}
        -DMODE=${mode}
        -DBUILD_DIR=${PROJECT_BINARY_DIR}
        -DPROJECT_SOURCE=${PROJECT_SOURCE_DIR}
        -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/installed_${mode}
        -DCONFIG=$<CONFIG>
        -DGENERATOR=${CMAKE_GENERATOR}
        -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
        -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
        -DEXPECTED_VERSION=${PROJECT_VERSION}
        -DSHARED_DIR=${PRESCIENT_SHARED_DIR}
        "-DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}"
        -P ${CMAKE_CURRENT_SOURCE_DIR}/run_installed.cmake)
    set_tests_properties(${_name} PROPERTIES TIMEOUT 300 LABELS package SKIP_REGULAR_EXPRESSION "skipped: ")
  endforeach()
endif()
