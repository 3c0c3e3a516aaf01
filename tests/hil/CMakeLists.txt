# Host tools of hil/: the demonstration format and the datasets.
if(PRESCIENT_HOST_TOOLS AND NOT CMAKE_CROSSCOMPILING)
  prescient_add_test(hil_datasets_test SOURCES datasets_test.cpp LIBS prescient_hil_datasets)
  target_compile_definitions(hil_datasets_test PRIVATE PRESCIENT_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
  prescient_add_test(hil_clairvoyant_test SOURCES clairvoyant_test.cpp LIBS prescient_hil_replay)
  prescient_add_test(hil_replay_test SOURCES replay_test.cpp LIBS prescient_hil_replay)
  add_dependencies(hil_replay_test datasets)
  target_compile_definitions(hil_replay_test PRIVATE PRESCIENT_DATASETS_DIR="${CMAKE_BINARY_DIR}/datasets")
endif()
