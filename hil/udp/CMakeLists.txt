# The real link over UDP (issue 6): `prescient-hil udp` and its three roles.
add_library(prescient_hil_udp STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/udp_internal.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/udp_roles.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/udp_session.cpp)
target_include_directories(prescient_hil_udp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(prescient_hil_udp PUBLIC prescient_hil_replay)
target_compile_options(prescient_hil_udp PRIVATE ${PRESCIENT_WARN_FLAGS})
target_sources(prescient-hil PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/udp_command.cpp)
target_link_libraries(prescient-hil PRIVATE prescient_hil_udp)
