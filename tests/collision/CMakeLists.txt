prescient_add_test(collision_test SOURCES collision_test.cpp)
# The same tests on the second generated robot, iCubGenova03 (issue 14).
prescient_add_test(collision_genova03_test SOURCES collision_test.cpp)
target_compile_definitions(collision_genova03_test PRIVATE PRESCIENT_TEST_ROBOT_GENOVA03)
