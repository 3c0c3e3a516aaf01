# ctest tests of the installed package, each on its own fresh install of the
# build tree (cmake --install BUILD_DIR --prefix WORK_DIR/prefix):
#   MODE=example    configure, build and run examples/controller (find_package)
#                   against the prefix only: the controller driven by packets
#   MODE=pkgconfig  compile and run tests/package/pkgconfig_consumer.cpp with
#                   `pkg-config --cflags --libs prescient` from the prefix
#   MODE=codegen    the installed prescient-codegen with the installed tables
#                   regenerates generated/prescient/icub_nancy01/robot.hpp (needs ../shared;
#                   prints "skipped: ..." otherwise)
cmake_minimum_required(VERSION 3.16)
include(${CMAKE_CURRENT_LIST_DIR}/run_common.cmake)
require_vars(run_installed.cmake MODE BUILD_DIR PROJECT_SOURCE WORK_DIR CXX_COMPILER EXPECTED_VERSION)
set(prefix ${WORK_DIR}/prefix)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

set(RUN_LABEL "${MODE} test")

run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix} --config ${CONFIG})

if(MODE STREQUAL "example")
  set(example_build ${WORK_DIR}/build)
  set(make_program)
  if(MAKE_PROGRAM)
    set(make_program -DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM})
  endif()
  if(LAUNCHER)  # the build's compiler launcher (ccache), for rebuilds only
    list(APPEND make_program -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
  endif()
  run("configure examples/controller" ${CMAKE_COMMAND} -S ${PROJECT_SOURCE}/examples/controller -B ${example_build}
    -G ${GENERATOR} ${make_program} -DCMAKE_BUILD_TYPE=${CONFIG} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
  # The package must come from the fresh prefix, not from a build tree or another installation.
  file(STRINGS ${example_build}/CMakeCache.txt found_dir REGEX "^prescient_DIR:")
  string(REGEX REPLACE "^prescient_DIR:[A-Z]+=" "" found_dir "${found_dir}")
  get_filename_component(found_dir "${found_dir}" REALPATH)
  get_filename_component(real_prefix "${prefix}" REALPATH)
  string(FIND "${found_dir}/" "${real_prefix}/" at)
  if(NOT at EQUAL 0)
    message(FATAL_ERROR "example test: prescient found at '${found_dir}', not under ${prefix}")
  endif()
  run("build examples/controller" ${CMAKE_COMMAND} --build ${example_build} --config ${CONFIG})
  find_program(example_exe controller_example PATHS ${example_build} ${example_build}/${CONFIG} NO_DEFAULT_PATH)
  if(NOT example_exe)
    message(FATAL_ERROR "example test: controller_example not found in ${example_build}")
  endif()
  run("run controller_example" ${example_exe})
  message(STATUS "example test: examples/controller built on ${prefix} and printed:\n${last_output}")

elseif(MODE STREQUAL "pkgconfig")
  find_program(PKG_CONFIG_EXE NAMES pkg-config pkgconf REQUIRED)
  file(GLOB_RECURSE pc_files ${prefix}/*/prescient.pc)
  if(NOT pc_files)
    message(FATAL_ERROR "pkgconfig test: no prescient.pc under ${prefix}")
  endif()
  list(GET pc_files 0 pc_file)
  get_filename_component(pc_dir ${pc_file} DIRECTORY)
  set(ENV{PKG_CONFIG_PATH} "${pc_dir}")
  run("pkg-config --modversion" ${PKG_CONFIG_EXE} --modversion prescient)
  string(STRIP "${last_output}" modversion)
  if(NOT modversion STREQUAL EXPECTED_VERSION)
    message(FATAL_ERROR "pkgconfig test: prescient.pc says version '${modversion}', expected '${EXPECTED_VERSION}'")
  endif()
  run("pkg-config --cflags --libs" ${PKG_CONFIG_EXE} --cflags --libs prescient)
  string(STRIP "${last_output}" flags)
  separate_arguments(flag_list UNIX_COMMAND "${flags}")
  # The first include directory must be the prefix's (the .pc file is relocatable).
  list(FILTER flag_list INCLUDE REGEX "^-I")
  list(GET flag_list 0 first_include)
  string(REGEX REPLACE "^-I" "" first_include "${first_include}")
  get_filename_component(first_include "${first_include}" REALPATH)
  get_filename_component(real_prefix "${prefix}" REALPATH)
  if(NOT first_include STREQUAL "${real_prefix}/include")
    message(FATAL_ERROR "pkgconfig test: the flags '${flags}' do not point into ${prefix}")
  endif()
  separate_arguments(flag_list UNIX_COMMAND "${flags}")
  set(exe ${WORK_DIR}/pkgconfig_consumer)
  set(launcher)
  if(LAUNCHER)
    set(launcher ${LAUNCHER})
  endif()
  # Compile (--cflags) and link (--libs) apart, as a build system would.
  run("pkg-config --cflags" ${PKG_CONFIG_EXE} --cflags prescient)
  separate_arguments(cflags UNIX_COMMAND "${last_output}")
  run("pkg-config --libs" ${PKG_CONFIG_EXE} --libs prescient)
  separate_arguments(libs UNIX_COMMAND "${last_output}")
  run("compile with `pkg-config --cflags prescient`" ${launcher} ${CXX_COMPILER} -std=c++17 -O1 ${cflags}
    -c ${PROJECT_SOURCE}/tests/package/pkgconfig_consumer.cpp -o ${exe}.o)
  run("link with `pkg-config --libs prescient`" ${CXX_COMPILER} ${exe}.o -o ${exe} ${libs})
  run("run pkgconfig_consumer" ${exe})
  string(REGEX MATCH "^[^\n]*" first_line "${last_output}")
  if(NOT first_line STREQUAL EXPECTED_VERSION)
    message(FATAL_ERROR "pkgconfig test: consumer printed '${first_line}', expected '${EXPECTED_VERSION}'")
  endif()
  message(STATUS "pkgconfig test: built with `pkg-config --cflags --libs prescient` = ${flags}\nit printed:\n${last_output}")

elseif(MODE STREQUAL "codegen")
  set(codegen ${prefix}/bin/prescient-codegen)
  set(tables ${prefix}/share/prescient/codegen)
  foreach(f ${codegen} ${tables}/robot/icub_joints.tsv ${tables}/robot/icub_frames.tsv ${tables}/robot/icub_channels.tsv
            ${tables}/robot/icub_posture.tsv ${tables}/promp/README.md
            ${tables}/promp/specs/putaside_box.spec)
    if(NOT EXISTS ${f})
      message(FATAL_ERROR "codegen test: ${f} is not installed")
    endif()
  endforeach()
  if(NOT SHARED_DIR OR NOT EXISTS ${SHARED_DIR}/robots/icub-models/iCub/robots/iCubNancy01/model.urdf)
    message(STATUS "skipped: model not found (${SHARED_DIR}/robots); installed files present")
    return()
  endif()
  set(out ${WORK_DIR}/tables/icub_nancy01)
  run("installed prescient-codegen robot" ${codegen} robot
    --urdf ${SHARED_DIR}/robots/icub-models/iCub/robots/iCubNancy01/model.urdf
    --package-root ${SHARED_DIR}/robots/icub-models
    --joint-table ${tables}/robot/icub_joints.tsv --frame-table ${tables}/robot/icub_frames.tsv
    --channel-table ${tables}/robot/icub_channels.tsv --posture-table ${tables}/robot/icub_posture.tsv --out ${out})
  # Byte for byte, except the banner lines naming the tables' paths (their sha256 lines are compared).
  foreach(which new committed)
    if(which STREQUAL "new")
      file(READ ${out}/robot.hpp text)
    else()
      file(READ ${PROJECT_SOURCE}/generated/prescient/icub_nancy01/robot.hpp text)
    endif()
    string(REGEX REPLACE "// Input: [^\n]*\\.tsv\n" "// Input: <table>\n" text "${text}")
    set(${which} "${text}")
  endforeach()
  if(NOT new STREQUAL committed)
    message(FATAL_ERROR "codegen test: the installed generator and tables do not reproduce generated/prescient/icub_nancy01/robot.hpp (see ${out})")
  endif()
  message(STATUS "codegen test: ${codegen} with ${tables}/robot/*.tsv reproduces generated/prescient/icub_nancy01/robot.hpp")
else()
  message(FATAL_ERROR "run_installed.cmake: unknown MODE '${MODE}'")
endif()
