# Host tools that drive the real runtime: prescient-hil (summary, datasets,
# replay, reports) and prescient-qp. Parts live in sub-folders, each adding its
# sources to an executable and registering subcommands (host/common/subcommand.hpp).
# Shared host code of the HIL tools: the demonstration file format.
add_library(prescient_hil_common STATIC common/demo_csv.cpp)
target_include_directories(prescient_hil_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(prescient_hil_common PUBLIC prescient_host_common prescient::runtime)
target_compile_options(prescient_hil_common PRIVATE ${PRESCIENT_WARN_FLAGS})

# Without the host tools (a cross build with PRESCIENT_HOST_DATASETS_DIR):
# only the libraries of the datasets and the replay, for the target's tests.
set(_parts datasets replay)
if(PRESCIENT_HOST_TOOLS)
  add_executable(prescient-hil main.cpp)
  target_link_libraries(prescient-hil PRIVATE prescient_hil_common prescient_host_common prescient::runtime)
  target_compile_options(prescient-hil PRIVATE ${PRESCIENT_WARN_FLAGS})
  set(_parts summary qp promp datasets replay udp plant)
endif()

foreach(part ${_parts})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt AND NOT part IN_LIST PRESCIENT_SKIP_MODULES)
    add_subdirectory(${part})
  endif()
endforeach()
