target_sources(prescient_runtime PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/packet.cpp)
