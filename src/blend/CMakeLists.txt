target_sources(prescient_runtime PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/status.cpp ${CMAKE_CURRENT_SOURCE_DIR}/blend.cpp)
