# Kinematics tests. runtime_test needs no oracle library and also runs
# cross-compiled; the KDL oracle tests are host-only.
prescient_add_test(kinematics_runtime_test SOURCES runtime_test.cpp)

if(NOT CMAKE_CROSSCOMPILING)
  # Debian's urdf.pc (required by kdl_parser.pc) names a missing pluginlib.pc,
  # so link KDL and kdl_parser directly.
  find_library(KDL_LIBRARY orocos-kdl REQUIRED)
  find_library(KDL_PARSER_LIBRARY kdl_parser REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(KDL_TINYXML REQUIRED IMPORTED_TARGET tinyxml tinyxml2 urdfdom)
  add_library(prescient_kdl_oracle INTERFACE)
  target_link_libraries(prescient_kdl_oracle INTERFACE ${KDL_PARSER_LIBRARY} ${KDL_LIBRARY} PkgConfig::KDL_TINYXML)
  add_library(PkgConfig::KDL_ORACLE ALIAS prescient_kdl_oracle)

  # iCubNancy01: the committed generated tables.
  prescient_add_test(kinematics_kdl_nancy01_test SOURCES kdl_oracle_test.cpp LIBS PkgConfig::KDL_ORACLE)
  target_compile_definitions(kinematics_kdl_nancy01_test PRIVATE
    PRESCIENT_TEST_ROBOT_HEADER=<prescient/icub_nancy01/robot.hpp>
    PRESCIENT_TEST_ROBOT_NS=prescient::generated::icub_nancy01
    PRESCIENT_TEST_URDF="robots/icub-models/iCub/robots/iCubNancy01/model.urdf")

  # iCubGenova03: generated into the build tree (never committed) by the same
  # generator, to prove nothing in it or in the runtime is specific to one robot.
  set(_genova_urdf ${PRESCIENT_SHARED_DIR}/robots/icub-models/iCub/robots/iCubGenova03/model.urdf)
  if(PRESCIENT_HOST_TOOLS AND EXISTS ${_genova_urdf})
    set(_genova_out ${CMAKE_BINARY_DIR}/generated-test/icub_genova03)
    add_custom_command(OUTPUT ${_genova_out}/robot.hpp
      COMMAND prescient-codegen robot --urdf ${_genova_urdf}
              --package-root ${PRESCIENT_SHARED_DIR}/robots/icub-models --out ${_genova_out}
      DEPENDS prescient-codegen ${_genova_urdf}
      COMMENT "Generating iCubGenova03 tables (test only)")
    add_custom_target(generate_genova03 DEPENDS ${_genova_out}/robot.hpp)
    prescient_add_test(kinematics_kdl_genova03_test SOURCES kdl_oracle_test.cpp LIBS PkgConfig::KDL_ORACLE)
    add_dependencies(kinematics_kdl_genova03_test generate_genova03)
    target_include_directories(kinematics_kdl_genova03_test PRIVATE ${CMAKE_BINARY_DIR}/generated-test)
    target_compile_definitions(kinematics_kdl_genova03_test PRIVATE
      PRESCIENT_TEST_ROBOT_HEADER=<prescient/icub_genova03/robot.hpp>
      PRESCIENT_TEST_ROBOT_NS=prescient::generated::icub_genova03
      PRESCIENT_TEST_URDF="robots/icub-models/iCub/robots/iCubGenova03/model.urdf")
  else()
    add_test(NAME kinematics_kdl_genova03_test
      COMMAND sh -c "echo 'skipped: model not found: ${_genova_urdf} (or host tools off)'; exit 77")
    set_tests_properties(kinematics_kdl_genova03_test PROPERTIES SKIP_RETURN_CODE 77)
  endif()
endif()
