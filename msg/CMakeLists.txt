cmake_minimum_required(VERSION 3.16)
project(gaitopt_msgs)

# Interfaces of the gaitopt ROS 2 node (crates/ros/src/, the gaitopt-ros crate, mirrors
# them field for field). Builds with colcon in a ROS 2 install, or with plain
# cmake against the PyPI ROS wheels (tests/rclpy/setup.sh).

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(action_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/GaitPhase.msg"
  "msg/GaitTrajectory.msg"
  "msg/LegSetpoint.msg"
  "msg/GaitSetpoint.msg"
  "srv/OptimizeGait.srv"
  "srv/LoadLibrary.srv"
  "action/OptimizeGait.action"
  DEPENDENCIES std_msgs builtin_interfaces action_msgs geometry_msgs
)

# PyPI-wheel builds only: several wheels export imported targets whose include
# path is their build container's /opt/python/cp311-cp311/include/python3.11,
# which does not exist here and fails CMake's generate step. Point such
# targets at this machine's Python and NumPy headers. A normal ROS install has
# no such paths, so this does nothing there.
get_property(_gaitopt_targets DIRECTORY PROPERTY IMPORTED_TARGETS)
set(_gaitopt_bad_targets "")
foreach(_t IN LISTS _gaitopt_targets)
  get_target_property(_inc ${_t} INTERFACE_INCLUDE_DIRECTORIES)
  if(_inc AND "${_inc}" MATCHES "/opt/python/")
    list(APPEND _gaitopt_bad_targets ${_t})
  endif()
endforeach()
# imported targets of other directories (found through dependencies)
foreach(_t
    Python3::Python Python3::Module Python3::NumPy
    rosidl_generator_py::rosidl_generator_py
    rclpy::rclpy)
  if(TARGET ${_t})
    get_target_property(_inc ${_t} INTERFACE_INCLUDE_DIRECTORIES)
    if(_inc AND "${_inc}" MATCHES "/opt/python/")
      list(APPEND _gaitopt_bad_targets ${_t})
    endif()
  endif()
endforeach()
if(_gaitopt_bad_targets)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
  foreach(_t IN LISTS _gaitopt_bad_targets)
    get_target_property(_inc ${_t} INTERFACE_INCLUDE_DIRECTORIES)
    set(_fixed "")
    foreach(_d IN LISTS _inc)
      if(NOT "${_d}" MATCHES "/opt/python/")
        list(APPEND _fixed "${_d}")
      endif()
    endforeach()
    list(APPEND _fixed ${Python3_INCLUDE_DIRS} ${Python3_NumPy_INCLUDE_DIRS})
    list(REMOVE_DUPLICATES _fixed)
    set_target_properties(${_t} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_fixed}")
    message(STATUS "gaitopt_msgs: fixed the /opt/python include path of ${_t}")
  endforeach()
endif()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
