# prescient-qp: QPS reader + proximal-point driver around the runtime QP solver (host only;
# the solver is instantiated on Eigen::Dynamic sizes here). Not a prescient-hil subcommand.
add_library(prescient_qp_host STATIC qps_reader.cpp qp_host.cpp)
target_include_directories(prescient_qp_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(prescient_qp_host PUBLIC prescient::runtime)
target_compile_options(prescient_qp_host PRIVATE ${PRESCIENT_WARN_FLAGS})

add_executable(prescient-qp main.cpp)
target_link_libraries(prescient-qp PRIVATE prescient_qp_host)
target_compile_options(prescient-qp PRIVATE ${PRESCIENT_WARN_FLAGS})
