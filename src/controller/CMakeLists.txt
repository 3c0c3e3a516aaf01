target_sources(prescient_runtime PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/stage_timer.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/controller.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/icub_nancy01.cpp)
