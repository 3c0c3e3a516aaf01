# qp: solver tests (random KKT + oracles, degeneracy, infeasibility, warm start, allocations)
prescient_add_test(qp_random_test SOURCES test_qp_random.cpp LABELS qp TIMEOUT 300)
prescient_add_test(qp_cases_test SOURCES test_qp_cases.cpp LABELS qp TIMEOUT 300)
# The Maros-Meszaros set needs the host QPS reader (built with the host tools).
if(TARGET prescient_qp_host)
  prescient_add_test(qp_maros_meszaros_test SOURCES test_qp_maros_meszaros.cpp LIBS prescient_qp_host LABELS qp TIMEOUT 300)
endif()
# prescient-qp as a tool: size limits, error lines and exit codes (generated inputs).
if(TARGET prescient-qp)
  prescient_add_test(qps_tool_test SOURCES test_qps_tool.cpp LIBS prescient_qp_host LABELS qp TIMEOUT 120)
  target_compile_definitions(qps_tool_test PRIVATE PRESCIENT_QP_EXE="$<TARGET_FILE:prescient-qp>")
  add_dependencies(qps_tool_test prescient-qp)
endif()
