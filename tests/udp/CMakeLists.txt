# The real link over UDP: a short real-time session (operator, delay relay and
# robot as three prescient-hil processes on loopback) against the in-process
# replay of the same motion and seed. Label `realtime` (ctest -L realtime / -LE
# realtime): it runs in wall-clock time (~13 s) and measures deadline misses.
if(PRESCIENT_HOST_TOOLS AND NOT CMAKE_CROSSCOMPILING AND TARGET prescient_hil_udp)
  prescient_add_test(udp_session_test SOURCES udp_test.cpp LIBS prescient_hil_udp LABELS realtime TIMEOUT 120)
  # Alone (RUN_SERIAL): under ctest -j the other tests' load would count as its deadline misses.
  set_tests_properties(udp_session_test PROPERTIES RUN_SERIAL TRUE)
  add_dependencies(udp_session_test datasets prescient-hil)
  target_compile_definitions(udp_session_test PRIVATE
    PRESCIENT_DATASETS_DIR="${CMAKE_BINARY_DIR}/datasets"
    PRESCIENT_HIL_EXE="$<TARGET_FILE:prescient-hil>"
    PRESCIENT_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
endif()
# The UDP robot role with the MuJoCo plant (issue 12): a short session, no fall, slip bound.
if(PRESCIENT_HOST_TOOLS AND NOT CMAKE_CROSSCOMPILING AND TARGET prescient_hil_udp AND TARGET prescient_hil_plant)
  prescient_add_test(udp_plant_test SOURCES udp_plant_test.cpp LIBS prescient_hil_udp LABELS realtime TIMEOUT 90)
  add_dependencies(udp_plant_test datasets prescient-hil)
  target_compile_definitions(udp_plant_test PRIVATE
    PRESCIENT_DATASETS_DIR="${CMAKE_BINARY_DIR}/datasets"
    PRESCIENT_HIL_EXE="$<TARGET_FILE:prescient-hil>"
    PRESCIENT_NANCY_URDF="${PRESCIENT_SHARED_DIR}/robots/icub-models/iCub/robots/iCubNancy01/model.urdf"
    PRESCIENT_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
endif()
