# nudge_msgs as a ROS 2 interface package, for a ROS 2 workspace (colcon build). nudge's own
# build does not use this file: it generates the same .msg files through
# cmake/NudgeRos2Interfaces.cmake (rosidl translate + idlc), without ROS 2.
cmake_minimum_required(VERSION 3.8)
project(nudge_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/OperatorCommand.msg"
  "msg/SlaveState.msg"
  DEPENDENCIES std_msgs geometry_msgs)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
