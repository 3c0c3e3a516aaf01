# The `promp` subcommand (the trainer itself is host/promp: prescient_promp_training).

target_sources(prescient-codegen PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/promp_command.cpp)
target_link_libraries(prescient-codegen PRIVATE prescient_promp_training)

# check-generated-promp: regenerate generated/prescient/putaside_box into the build tree
# and compare byte for byte (also done by the ctest test promp_training_test).
add_custom_target(check-generated-promp
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_BINARY_DIR}/check-generated-promp
  COMMAND prescient-codegen promp --spec ${CMAKE_CURRENT_SOURCE_DIR}/specs/putaside_box.spec
          --data-root ${PRESCIENT_SHARED_DIR}/demos/PutasideBox
          --out ${CMAKE_BINARY_DIR}/check-generated-promp/putaside_box
  COMMAND ${CMAKE_COMMAND} -E compare_files ${CMAKE_BINARY_DIR}/check-generated-promp/putaside_box/promp_tables.hpp
          ${PROJECT_SOURCE_DIR}/generated/prescient/putaside_box/promp_tables.hpp
  COMMAND ${CMAKE_COMMAND} -E echo "check-generated-promp: generated/prescient/putaside_box is byte-identical to a fresh generation"
  DEPENDS prescient-codegen
  COMMENT "Regenerating generated/prescient/putaside_box and comparing byte for byte")
