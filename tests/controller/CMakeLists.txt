# The controller tick on the committed Multiple Tasks tables, driven by a test
# motion of the datasets generated at build time.
if(PRESCIENT_HOST_TOOLS AND NOT CMAKE_CROSSCOMPILING)
  prescient_add_test(controller_test SOURCES controller_test.cpp LIBS prescient_hil_replay)
  add_dependencies(controller_test datasets)
  target_compile_definitions(controller_test PRIVATE
    PRESCIENT_DATASETS_DIR="${CMAKE_BINARY_DIR}/datasets"
    PRESCIENT_GOLDEN="${PROJECT_SOURCE_DIR}/tests/golden/controller_bottle_table_00.csv")
endif()
