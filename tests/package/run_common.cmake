# run(<what> <command...>): the package tests' step runner (run_consumer.cmake,
# run_installed.cmake). Fails the test with RUN_LABEL, <what>, the exit code and
# the output; otherwise leaves the output in last_output.
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${RUN_LABEL}: ${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()
