# prescient-qp: QPS reader + proximal-point driver around the runtime QP solver (host only;
# the solver is instantiated on Eigen::Dynamic sizes here). Not a prescient-hil subcommand.
add_library(prescient_qp_host STATIC qps_reader.cpp qp_host.cpp qp_sequence.cpp)
target_include_directories(prescient_qp_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(prescient_qp_host PUBLIC prescient::runtime)
target_compile_options(prescient_qp_host PRIVATE ${PRESCIENT_WARN_FLAGS})

add_executable(prescient-qp main.cpp)
target_link_libraries(prescient-qp PRIVATE prescient_qp_host)
target_compile_options(prescient-qp PRIVATE ${PRESCIENT_WARN_FLAGS})
# --sequence (docs/QP_SEQUENCE.md) counts the heap allocations inside solve() with the tests'
# counting allocator (it interposes malloc & co. for the whole process: host tool only).
target_sources(prescient-qp PRIVATE sequence_replay.cpp ${PROJECT_SOURCE_DIR}/tests/support/alloc_counter.cpp)
target_include_directories(prescient-qp PRIVATE ${PROJECT_SOURCE_DIR}/tests)
