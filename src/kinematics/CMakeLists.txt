target_sources(prescient_runtime PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/status.cpp ${CMAKE_CURRENT_SOURCE_DIR}/icub_nancy01.cpp)
