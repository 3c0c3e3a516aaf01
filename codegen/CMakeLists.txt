# prescient-codegen: host tool. Subcommands live in sub-folders (robot/, promp/),
# each adding its sources to the executable and registering itself (see
# common/subcommand.hpp). Host tools may use exceptions; the runtime may not.
find_package(PkgConfig REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom console_bridge)
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)

add_library(prescient_codegen_common STATIC common/sha256.cpp common/output.cpp common/subcommand.cpp)
target_include_directories(prescient_codegen_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(prescient_codegen_common PRIVATE ${PRESCIENT_WARN_FLAGS})

add_executable(prescient-codegen main.cpp)
target_link_libraries(prescient-codegen PRIVATE prescient_codegen_common prescient::runtime)
target_compile_options(prescient-codegen PRIVATE ${PRESCIENT_WARN_FLAGS})

foreach(part robot promp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt AND NOT part IN_LIST PRESCIENT_SKIP_MODULES)
    add_subdirectory(${part})
  endif()
endforeach()
