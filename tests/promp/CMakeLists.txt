prescient_add_test(promp_conditioning_test SOURCES test_conditioning.cpp TIMEOUT 120)
prescient_add_test(promp_engine_test SOURCES test_engine.cpp TIMEOUT 120)
if(TARGET prescient_promp_eval)
  prescient_add_test(promp_training_test SOURCES test_training.cpp LIBS prescient_promp_eval TIMEOUT 120)
  target_compile_definitions(promp_training_test PRIVATE
    PRESCIENT_CODEGEN_EXE="$<TARGET_FILE:prescient-codegen>"
    PRESCIENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(promp_training_test prescient-codegen)
endif()
if(TARGET prescient_promp_eval)
  prescient_add_test(promp_loo_test SOURCES test_loo.cpp LIBS prescient_promp_eval TIMEOUT 120)
  target_compile_definitions(promp_loo_test PRIVATE PRESCIENT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
