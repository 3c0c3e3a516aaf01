# FCL (libfcl-dev 0.7) for capsule distances. Only the closed-form capsule
# routine is used in the runtime (see include/prescient/collision/self_collision.hpp).
find_package(fcl REQUIRED)
target_sources(prescient_runtime PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/status.cpp ${CMAKE_CURRENT_SOURCE_DIR}/icub_nancy01.cpp)
target_link_libraries(prescient_runtime PUBLIC fcl)
