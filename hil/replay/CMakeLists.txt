# The replay: simulate (the network and the controller's ticks), score (what
# the operator sees), report (text, CSV, SVG); dataset (inputs) and scenarios.
add_library(prescient_hil_replay STATIC ${CMAKE_CURRENT_SOURCE_DIR}/replay.cpp ${CMAKE_CURRENT_SOURCE_DIR}/simulate.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/score.cpp ${CMAKE_CURRENT_SOURCE_DIR}/report.cpp ${CMAKE_CURRENT_SOURCE_DIR}/dataset.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/scenarios.cpp ${CMAKE_CURRENT_SOURCE_DIR}/phases.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/clairvoyant.cpp ${CMAKE_CURRENT_SOURCE_DIR}/oracle.cpp)
target_include_directories(prescient_hil_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(prescient_hil_replay PUBLIC prescient_hil_datasets prescient_hil_common prescient_promp_training)
target_compile_options(prescient_hil_replay PRIVATE ${PRESCIENT_WARN_FLAGS})
if(NOT TARGET prescient-hil)
  return()  # a cross build: the library only, for the target's controller test
endif()
target_sources(prescient-hil PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/replay_command.cpp)
target_link_libraries(prescient-hil PRIVATE prescient_hil_replay prescient_promp_training)
target_compile_definitions(prescient-hil PRIVATE PRESCIENT_DATASETS_DIR="${CMAKE_BINARY_DIR}/datasets")
