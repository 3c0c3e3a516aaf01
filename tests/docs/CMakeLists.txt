# equations_map_test: docs/EQUATIONS.md names, for every equation of the paper's
#   supplement the code implements, a file and a function; the check fails when
#   a file or function does not exist, when the file does not name the equation,
#   or when the code names an equation the map lacks (check_equations.cmake).
add_test(NAME equations_map_test
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_equations.cmake)
set_tests_properties(equations_map_test PROPERTIES TIMEOUT 60 LABELS docs)

# readme_commands_test: the README's test command is the one .ci/run runs
#   (check_readme_commands.cmake), so the two cannot drift apart.
add_test(NAME readme_commands_test
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_readme_commands.cmake)
set_tests_properties(readme_commands_test PROPERTIES TIMEOUT 60 LABELS docs)

# naming_style_test: one naming style across the runtime's modules (naming_style.sh
#   says which); fails on a camelCase data member, variable or parameter.
find_program(PRESCIENT_BASH bash)
add_test(NAME naming_style_selftest COMMAND ${PRESCIENT_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/naming_style.sh --selftest)
add_test(NAME naming_style_test
  COMMAND ${PRESCIENT_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/naming_style.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(naming_style_test naming_style_selftest PROPERTIES TIMEOUT 60 LABELS docs)
