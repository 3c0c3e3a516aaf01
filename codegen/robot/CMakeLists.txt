target_sources(prescient-codegen PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/robot_command.cpp)
# The robot generator's library: reused by tests (capsule fit, COLLADA reader, segment distance).
add_library(prescient_codegen_robot STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/robot_gen.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/geometry.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/collada.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/emit_robot.cpp)
target_include_directories(prescient_codegen_robot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(prescient_codegen_robot PUBLIC prescient_host_common prescient::runtime PkgConfig::URDFDOM PkgConfig::TINYXML)
target_compile_options(prescient_codegen_robot PRIVATE ${PRESCIENT_WARN_FLAGS})
target_link_libraries(prescient-codegen PRIVATE prescient_codegen_robot)
target_compile_definitions(prescient-codegen PRIVATE PRESCIENT_CODEGEN_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
