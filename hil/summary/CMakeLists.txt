target_sources(prescient-hil PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/summary.cpp)
