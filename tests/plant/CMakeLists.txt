# The physics plant (hil/plant): the URDF -> MJCF step checked against the
# generated tables, bad inputs, and one motion replayed with physics.
if(PRESCIENT_HOST_TOOLS AND NOT CMAKE_CROSSCOMPILING AND TARGET prescient_hil_plant)
  prescient_add_test(plant_test SOURCES plant_test.cpp LIBS prescient_hil_plant TIMEOUT 120)
  add_dependencies(plant_test datasets prescient-hil)
  target_compile_definitions(plant_test PRIVATE PRESCIENT_DATASETS_DIR="${CMAKE_BINARY_DIR}/datasets"
    PRESCIENT_HIL_EXE="$<TARGET_FILE:prescient-hil>" PRESCIENT_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
endif()
