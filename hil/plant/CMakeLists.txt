# The physics plant (issue 12): a MuJoCo model of the robot built from the URDF
# by MuJoCo's own URDF import, and the plant the replay can drive instead of
# taking the IK's integrated state as the executed posture. Host tools only:
# the runtime never links MuJoCo.
find_package(mujoco 2.2 REQUIRED)
# Debian's libmujoco-dev 2.2.2 exports /usr/include/libqhull_r/ (a build-time
# dependency of MuJoCo itself, not needed by its public headers) among its
# include directories; CMake refuses a missing one. Keep the existing ones.
get_target_property(_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_mujoco_existing "")
foreach(_d IN LISTS _mujoco_includes)
  if(EXISTS "${_d}")
    list(APPEND _mujoco_existing "${_d}")
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mujoco_existing}")
find_package(PkgConfig REQUIRED)
pkg_check_modules(PLANT_TINYXML REQUIRED IMPORTED_TARGET tinyxml)
add_library(prescient_hil_plant STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/mjcf.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/mujoco_plant.cpp)
target_include_directories(prescient_hil_plant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(prescient_hil_plant PUBLIC prescient_host_common prescient::runtime mujoco::mujoco PkgConfig::PLANT_TINYXML)
target_compile_options(prescient_hil_plant PRIVATE ${PRESCIENT_WARN_FLAGS})
target_sources(prescient-hil PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/mjcf_command.cpp ${CMAKE_CURRENT_SOURCE_DIR}/plant_play_command.cpp)
target_link_libraries(prescient-hil PRIVATE prescient_hil_plant)
target_compile_definitions(prescient-hil PRIVATE
  PRESCIENT_NANCY_URDF="${PRESCIENT_SHARED_DIR}/robots/icub-models/iCub/robots/iCubNancy01/model.urdf")
# The replay's physics report and plots (needs the replay's MotionReport).
target_sources(prescient_hil_plant PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/plant_report.cpp)
target_link_libraries(prescient_hil_plant PUBLIC prescient_hil_replay)
# The UDP robot role's --plant mujoco (hil/udp/udp_roles.cpp).
if(TARGET prescient_hil_udp)
  target_link_libraries(prescient_hil_udp PUBLIC prescient_hil_plant)
  target_compile_definitions(prescient_hil_udp PRIVATE PRESCIENT_HAVE_PLANT=1)
endif()
