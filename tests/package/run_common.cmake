# The package tests' common steps (run_consumer.cmake, run_installed.cmake).

# require_vars(<script> <var>...): each -D<var>=... must be given; CONFIG defaults to Release.
macro(require_vars script)
  foreach(var ${ARGN})
    if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
      message(FATAL_ERROR "${script}: -D${var}=... is required")
    endif()
  endforeach()
  if(NOT CONFIG)
    set(CONFIG Release)
  endif()
endmacro()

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
