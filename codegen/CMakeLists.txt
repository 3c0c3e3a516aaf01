# prescient-codegen: host tool. Subcommands live in sub-folders (robot/, promp/),
# each adding its sources to the executable and registering itself (see
# host/common/subcommand.hpp). Host tools may use exceptions; the runtime may not.
find_package(PkgConfig REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom console_bridge)
pkg_check_modules(TINYXML REQUIRED IMPORTED_TARGET tinyxml)

add_executable(prescient-codegen main.cpp)
target_link_libraries(prescient-codegen PRIVATE prescient_host_common prescient::runtime)
target_compile_options(prescient-codegen PRIVATE ${PRESCIENT_WARN_FLAGS})

foreach(part robot promp)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt AND NOT part IN_LIST PRESCIENT_SKIP_MODULES)
    add_subdirectory(${part})
  endif()
endforeach()

# check-generated: regenerate the committed robot tables into the build tree and
# compare byte for byte (also a ctest test: codegen_robot_test). Needs ../shared.
set(_nancy_urdf ${PRESCIENT_SHARED_DIR}/robots/icub-models/iCub/robots/iCubNancy01/model.urdf)
set(_genova_urdf ${PRESCIENT_SHARED_DIR}/robots/icub-models/iCub/robots/iCubGenova03/model.urdf)
add_custom_target(check-generated
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_BINARY_DIR}/check-generated
  COMMAND prescient-codegen robot --urdf ${_nancy_urdf}
          --package-root ${PRESCIENT_SHARED_DIR}/robots/icub-models
          --out ${CMAKE_BINARY_DIR}/check-generated/prescient/icub_nancy01
  COMMAND ${CMAKE_COMMAND} -E compare_files ${CMAKE_BINARY_DIR}/check-generated/prescient/icub_nancy01/robot.hpp
          ${PROJECT_SOURCE_DIR}/generated/prescient/icub_nancy01/robot.hpp
  COMMAND ${CMAKE_COMMAND} -E compare_files ${CMAKE_BINARY_DIR}/check-generated/prescient/icub_nancy01/report.md
          ${PROJECT_SOURCE_DIR}/generated/prescient/icub_nancy01/report.md
  COMMAND ${CMAKE_COMMAND} -E echo "check-generated: generated/prescient/icub_nancy01 is byte-identical to a fresh generation"
  COMMAND prescient-codegen robot --urdf ${_genova_urdf}
          --package-root ${PRESCIENT_SHARED_DIR}/robots/icub-models
          --out ${CMAKE_BINARY_DIR}/check-generated/prescient/icub_genova03
  COMMAND ${CMAKE_COMMAND} -E compare_files ${CMAKE_BINARY_DIR}/check-generated/prescient/icub_genova03/robot.hpp
          ${PROJECT_SOURCE_DIR}/generated/prescient/icub_genova03/robot.hpp
  COMMAND ${CMAKE_COMMAND} -E compare_files ${CMAKE_BINARY_DIR}/check-generated/prescient/icub_genova03/report.md
          ${PROJECT_SOURCE_DIR}/generated/prescient/icub_genova03/report.md
  COMMAND ${CMAKE_COMMAND} -E echo "check-generated: generated/prescient/icub_genova03 is byte-identical to a fresh generation"
  DEPENDS prescient-codegen
  COMMENT "Regenerating generated/prescient/icub_nancy01 and generated/prescient/icub_genova03 and comparing byte for byte")
