cmake_minimum_required(VERSION 3.21)
project(ps_guidance_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

# Workaround for the community PyPI ROS wheels: their exported
# <pkg>__rosidl_generator_py targets carry the include directories of the
# manylinux image they were built in (.../opt/python/cp311-cp311/...), which do
# not exist here. Point those imported targets at this interpreter's headers
# and numpy. On a regular ROS 2 installation the condition never matches.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
get_directory_property(_imported_targets IMPORTED_TARGETS)
foreach(_target IN LISTS _imported_targets)
  get_target_property(_includes ${_target} INTERFACE_INCLUDE_DIRECTORIES)
  if(_includes AND "${_includes}" MATCHES "opt/python/cp3")
    set_target_properties(${_target} PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${Python3_INCLUDE_DIRS};${Python3_NumPy_INCLUDE_DIRS}")
  endif()
endforeach()

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/VehicleState.msg"
  "msg/GuidanceCommand.msg"
  "msg/GuidancePlan.msg"
  DEPENDENCIES std_msgs geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
