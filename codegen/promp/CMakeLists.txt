# ProMP training (host): a library shared by the `promp` subcommand, the
# prescient-hil evaluation and the tests, plus the subcommand itself.
add_library(prescient_promp_training STATIC ${CMAKE_CURRENT_SOURCE_DIR}/training.cpp)
target_include_directories(prescient_promp_training PUBLIC ${PROJECT_SOURCE_DIR}/codegen)
target_link_libraries(prescient_promp_training PUBLIC prescient_codegen_common prescient::runtime)
target_compile_options(prescient_promp_training PRIVATE ${PRESCIENT_WARN_FLAGS})

target_sources(prescient-codegen PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/promp_command.cpp)
target_link_libraries(prescient-codegen PRIVATE prescient_promp_training)
