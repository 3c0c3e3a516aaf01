# Driven by ctest (see CMakeLists.txt): install the build tree into a fresh
# prefix, build the consumer project against it, run it, check what it prints.
include(${CMAKE_CURRENT_LIST_DIR}/run_common.cmake)
require_vars(run_consumer.cmake BUILD_DIR PROJECT_SOURCE CONSUMER_SOURCE WORK_DIR GENERATOR CXX_COMPILER EXPECTED_VERSION)

set(prefix ${WORK_DIR}/prefix)
set(consumer_build ${WORK_DIR}/build)
set(extra_dir ${WORK_DIR}/generated_tus)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${extra_dir})

set(RUN_LABEL "package test")

# 1. Install.
run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix} --config ${CONFIG})

file(GLOB_RECURSE config_files ${prefix}/*/prescientConfig.cmake)
file(GLOB_RECURSE libraries ${prefix}/*/libprescient_runtime.a)
if(NOT config_files OR NOT libraries)
  message(FATAL_ERROR "package test: install tree ${prefix} lacks prescientConfig.cmake or libprescient_runtime.a")
endif()

# 2. Every public header and every generated header the source tree has must
#    be installed; each generated one gets a translation unit of the consumer.
file(GLOB_RECURSE public_headers RELATIVE ${PROJECT_SOURCE}/include ${PROJECT_SOURCE}/include/*.hpp)
foreach(h ${public_headers})
  if(NOT EXISTS ${prefix}/include/${h})
    message(FATAL_ERROR "package test: public header ${h} is not installed")
  endif()
endforeach()
file(GLOB_RECURSE generated_headers RELATIVE ${PROJECT_SOURCE}/generated ${PROJECT_SOURCE}/generated/*.hpp)
set(n 0)
foreach(h ${generated_headers})
  if(NOT EXISTS ${prefix}/include/${h})
    message(FATAL_ERROR "package test: generated header ${h} is not installed")
  endif()
  file(WRITE ${extra_dir}/generated_${n}.cpp "#include <${h}>\n")
  math(EXPR n "${n} + 1")
endforeach()

# 3. Configure and build the consumer against the install prefix only.
set(make_program)
if(MAKE_PROGRAM)
  set(make_program -DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM})
endif()
run("configure consumer" ${CMAKE_COMMAND} -S ${CONSUMER_SOURCE} -B ${consumer_build}
  -G ${GENERATOR} ${make_program}
  -DCMAKE_BUILD_TYPE=${CONFIG}
  -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
  -DCMAKE_PREFIX_PATH=${prefix}
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
  -DPRESCIENT_EXPECTED_PREFIX=${prefix}
  -DCONSUMER_EXTRA_SOURCES_DIR=${extra_dir})
run("build consumer" ${CMAKE_COMMAND} --build ${consumer_build} --config ${CONFIG})

# 4. Run it.
find_program(consumer_exe consumer PATHS ${consumer_build} ${consumer_build}/${CONFIG} NO_DEFAULT_PATH)
if(NOT consumer_exe)
  message(FATAL_ERROR "package test: consumer executable not found in ${consumer_build}")
endif()
run("run consumer" ${consumer_exe})
string(REGEX MATCH "^[^\n]*" first_line "${last_output}")
if(NOT first_line STREQUAL EXPECTED_VERSION)
  message(FATAL_ERROR "package test: consumer printed '${first_line}', expected '${EXPECTED_VERSION}'")
endif()
list(LENGTH generated_headers n_generated)
message(STATUS "package test: installed into ${prefix}; consumer built and printed:\n${last_output}"
  "(${n_generated} generated header(s) compiled from the install tree)")
