add_library(prescient_hil_datasets STATIC ${CMAKE_CURRENT_SOURCE_DIR}/datasets.cpp ${CMAKE_CURRENT_SOURCE_DIR}/retarget.cpp)
target_include_directories(prescient_hil_datasets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(prescient_hil_datasets PUBLIC prescient_hil_common)
target_compile_options(prescient_hil_datasets PRIVATE ${PRESCIENT_WARN_FLAGS})
if(NOT TARGET prescient-hil)
  # A cross build's tests read the host build's datasets (PRESCIENT_HOST_DATASETS_DIR).
  set(PRESCIENT_DATASETS_DIR ${PRESCIENT_HOST_DATASETS_DIR} CACHE INTERNAL "generated datasets")
  return()
endif()
target_sources(prescient-hil PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/datasets_command.cpp)
target_link_libraries(prescient-hil PRIVATE prescient_hil_datasets)

# The datasets are regenerated at build time (seeded, deterministic; ~6 s) into
# the build tree, never committed: build/datasets/<dataset>/{train,test}/*.csv,
# manifest.csv and one ProMP training spec per dataset.
set(PRESCIENT_DATASETS_DIR ${CMAKE_BINARY_DIR}/datasets CACHE INTERNAL "generated datasets")
set(_xsens_dir ${PRESCIENT_SHARED_DIR}/demos/PutasideBox)
set(_xsens_arg "")
if(EXISTS ${_xsens_dir}/p1.csv)
  set(_xsens_arg --xsens ${_xsens_dir})
endif()
add_custom_command(OUTPUT ${PRESCIENT_DATASETS_DIR}/manifest.csv
  COMMAND prescient-hil datasets --out ${PRESCIENT_DATASETS_DIR} ${_xsens_arg}
  DEPENDS prescient-hil
  COMMENT "Generating the datasets (Multiple Tasks, Obstacles, Goals, PutasideBox)")
add_custom_target(datasets ALL DEPENDS ${PRESCIENT_DATASETS_DIR}/manifest.csv)

# check-generated-multiple-tasks: retrain the committed Multiple Tasks ProMP
# tables from the regenerated datasets and compare byte for byte.
if(TARGET prescient-codegen)
  add_custom_target(check-generated-multiple-tasks
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_BINARY_DIR}/check-generated/prescient/multiple_tasks
    COMMAND prescient-codegen promp --spec ${PRESCIENT_DATASETS_DIR}/multiple_tasks.spec
            --out ${CMAKE_BINARY_DIR}/check-generated/prescient/multiple_tasks
    COMMAND ${CMAKE_COMMAND} -E compare_files ${CMAKE_BINARY_DIR}/check-generated/prescient/multiple_tasks/promp_tables.hpp
            ${PROJECT_SOURCE_DIR}/generated/prescient/multiple_tasks/promp_tables.hpp
    COMMAND ${CMAKE_COMMAND} -E echo "check-generated-multiple-tasks: generated/prescient/multiple_tasks is byte-identical"
    DEPENDS datasets prescient-codegen
    COMMENT "Retraining generated/prescient/multiple_tasks and comparing byte for byte")
endif()
