# ProMP evaluation (host): leave-one-out through the runtime engine, shared by
# `prescient-hil promp-eval` and tests/promp.
add_library(prescient_promp_eval STATIC ${CMAKE_CURRENT_SOURCE_DIR}/loo.cpp)
target_include_directories(prescient_promp_eval PUBLIC ${PROJECT_SOURCE_DIR}/hil)
target_link_libraries(prescient_promp_eval PUBLIC prescient_promp_training)
target_compile_options(prescient_promp_eval PRIVATE ${PRESCIENT_WARN_FLAGS})

target_sources(prescient-hil PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/promp_eval_command.cpp ${CMAKE_CURRENT_SOURCE_DIR}/promp_test_command.cpp)
target_link_libraries(prescient-hil PRIVATE prescient_promp_eval)
