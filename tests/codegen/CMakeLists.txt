# Code generator tests (host only): byte-for-byte regeneration of the committed
# tables, capsule enclosure, COLLADA transforms, bad-input handling.
if(PRESCIENT_HOST_TOOLS AND NOT CMAKE_CROSSCOMPILING)
  prescient_add_test(codegen_robot_test SOURCES robot_codegen_test.cpp LIBS prescient_codegen_robot)
  target_compile_definitions(codegen_robot_test PRIVATE
    PRESCIENT_CODEGEN_EXE="$<TARGET_FILE:prescient-codegen>"
    PRESCIENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PRESCIENT_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
  add_dependencies(codegen_robot_test prescient-codegen)
endif()
