# Fuzz targets (README.md here). Two builds of the same sources:
#  - PRESCIENT_FUZZ=ON (clang): libFuzzer binaries, -fsanitize=fuzzer,address,
#    undefined; .ci/run fuzzes each for a bounded time (run_fuzzers.sh);
#  - otherwise (the gcc host build, the sanitizer build): the same targets
#    with standalone_main.cpp, which runs them once over given files.
# Both register fuzz_<target>_corpus: the target over corpus/<target>/ (and
# the generated reproducers), the regression test of every input committed.
if(CMAKE_CROSSCOMPILING)
  return()
endif()

include(${CMAKE_CURRENT_SOURCE_DIR}/known_findings.cmake)
string(REPLACE ";" "," _known "${PRESCIENT_FUZZ_KNOWN_FINDINGS}")

add_library(prescient_fuzz_common STATIC fuzz_common.cpp)
target_include_directories(prescient_fuzz_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(prescient_fuzz_common PUBLIC PRESCIENT_FUZZ_KNOWN="${_known}")
target_compile_options(prescient_fuzz_common PRIVATE ${PRESCIENT_WARN_FLAGS})

# Reproducers too large to commit (the fuzzers' inputs are <= 4 KB), written
# at build time into the build tree by make_reproducers.cpp: 20,000 nested
# COLLADA <node>s (F7) and a 60,000-column QPS (F11).
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/generated-reproducers)
set(_gen_files ${_gen}/collada/repro-F7-20000-nested-nodes.dae ${_gen}/qps/repro-F11-60000-columns.qps)
add_executable(fuzz_make_reproducers make_reproducers.cpp)
add_custom_command(OUTPUT ${_gen_files}
  COMMAND fuzz_make_reproducers ${_gen}
  DEPENDS fuzz_make_reproducers
  COMMENT "Writing the large fuzz reproducers")
add_custom_target(fuzz_generated_reproducers DEPENDS ${_gen_files})
file(MAKE_DIRECTORY ${_gen}/collada ${_gen}/qps)

set(_sanitized FALSE)
if(PRESCIENT_SANITIZE OR PRESCIENT_FUZZ)
  set(_sanitized TRUE)
endif()
find_program(PRESCIENT_BASH bash)

# prescient_add_fuzzer(<target> LIBS ...): fuzz_<target> from fuzz_<target>.cpp.
function(prescient_add_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  set(exe fuzz_${name})
  if(PRESCIENT_FUZZ)
    add_executable(${exe} fuzz_${name}.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${exe} fuzz_${name}.cpp standalone_main.cpp)
  endif()
  target_link_libraries(${exe} PRIVATE prescient_fuzz_common ${F_LIBS})
  target_compile_options(${exe} PRIVATE ${PRESCIENT_WARN_FLAGS})
  set_property(GLOBAL APPEND PROPERTY PRESCIENT_FUZZERS ${name})
  set(dirs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set(_own_gen ${_gen_files})
  list(FILTER _own_gen INCLUDE REGEX "/${name}/")
  if(_own_gen)
    add_dependencies(${exe} fuzz_generated_reproducers)
    list(APPEND dirs ${_gen}/${name})
  endif()
  # -runs=0: a libFuzzer binary runs the inputs once and exits; the standalone main ignores options.
  add_test(NAME fuzz_${name}_corpus COMMAND ${exe} -runs=0 ${dirs})
  set_tests_properties(fuzz_${name}_corpus PROPERTIES LABELS fuzz TIMEOUT 300)
  # Known findings: the committed (and generated) reproducers run unmasked must still fail.
  if(_sanitized)
    foreach(f ${PRESCIENT_FUZZ_KNOWN_FINDINGS})
      file(GLOB _repro ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}/repro-${f}-*)
      set(_g ${_own_gen})
      list(FILTER _g INCLUDE REGEX "/repro-${f}-")
      list(APPEND _repro ${_g})
      if(_repro)
        add_test(NAME fuzz_known_${f}_${name}
          COMMAND ${PRESCIENT_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/check_known_findings.sh ${f} $<TARGET_FILE:${exe}> ${_repro})
        set_tests_properties(fuzz_known_${f}_${name} PROPERTIES LABELS "fuzz;fuzz-known" TIMEOUT 300)
      endif()
    endforeach()
  endif()
endfunction()

prescient_add_fuzzer(packet_decoder LIBS prescient::runtime)
prescient_add_fuzzer(receiver LIBS prescient::runtime)
prescient_add_fuzzer(controller LIBS prescient::runtime)
if(TARGET prescient_qp_host)
  prescient_add_fuzzer(qps LIBS prescient_qp_host)
endif()
if(TARGET prescient_promp_training)
  prescient_add_fuzzer(spec LIBS prescient_promp_training)
  prescient_add_fuzzer(training_csv LIBS prescient_promp_training)
endif()
if(TARGET prescient_hil_common)
  prescient_add_fuzzer(demo_csv LIBS prescient_hil_common)
endif()
if(TARGET prescient_codegen_robot)
  prescient_add_fuzzer(collada LIBS prescient_codegen_robot)
  prescient_add_fuzzer(urdf LIBS prescient_codegen_robot)
endif()

get_property(_fuzzers GLOBAL PROPERTY PRESCIENT_FUZZERS)
list(TRANSFORM _fuzzers PREPEND fuzz_ OUTPUT_VARIABLE _fuzz_exes)
add_custom_target(fuzzers DEPENDS ${_fuzz_exes})
