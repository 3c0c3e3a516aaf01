# Each runtime module adds its sources to prescient_runtime from its own folder.
# A module folder exists only once its issue has landed.
foreach(module common kinematics collision qp ik promp blend link controller)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt AND NOT module IN_LIST PRESCIENT_SKIP_MODULES)
    add_subdirectory(${module})
  endif()
endforeach()
