# ROS 2 message types from ROS 2's own definitions (third_party/ros2_interfaces/<pkg>/msg/*.msg,
# Apache-2.0) and nudge's own ROS 2 interface package (ros2/nudge_msgs: the link's two streams,
# a package a ROS 2 workspace can build too), generated at build time:
#   .msg --rosidl translate --to idl--> ROS 2 IDL --cmake/ros2_dds_idl.py--> rmw_cyclonedds's
#   wire naming (pkg::msg::dds_::Name_) --idlc--> C types and topic descriptors.
# Defines the static library nudge_ros2_msgs (nudge::ros2_msgs): the generated C, compiled as
# C; its headers are included as "<pkg>/msg/<Name>.h" (build tree only: they are an internal
# detail of nudge::net and nudge::ros2). The IDL is in <build>/ros2_idl/<pkg>/msg/<Name>.idl.
#
# Needs rosidl-tools, python3-rosidl and python3-empy (scripts/apt-packages.txt, [build]).
find_program(NUDGE_ROSIDL rosidl)
find_package(Python3 COMPONENTS Interpreter)
if(NOT NUDGE_ROSIDL OR NOT Python3_Interpreter_FOUND)
  message(FATAL_ERROR "nudge: ROS 2 message types need `rosidl` (apt install rosidl-tools python3-rosidl python3-empy)")
endif()

set(NUDGE_ROS2_MSGS
  builtin_interfaces/Time builtin_interfaces/Duration
  std_msgs/Header std_msgs/Bool std_msgs/String std_msgs/MultiArrayDimension std_msgs/MultiArrayLayout std_msgs/Float64MultiArray
  geometry_msgs/Vector3 geometry_msgs/Point geometry_msgs/Quaternion geometry_msgs/Pose geometry_msgs/PoseStamped
  geometry_msgs/Twist geometry_msgs/TwistStamped geometry_msgs/Wrench geometry_msgs/WrenchStamped
  geometry_msgs/Transform geometry_msgs/TransformStamped
  sensor_msgs/JointState sensor_msgs/Joy tf2_msgs/TFMessage
  nudge_msgs/OperatorCommand nudge_msgs/SlaveState)

set(NUDGE_ROS2_IDL_DIR ${PROJECT_BINARY_DIR}/ros2_idl)
set(NUDGE_ROS2_GEN_DIR ${PROJECT_BINARY_DIR}/ros2_gen)
# Where a package's .msg files are: nudge's own in ros2/, ROS 2's in third_party/.
function(_nudge_msg_dir pkg out)
  if(pkg STREQUAL "nudge_msgs")
    set(${out} ${PROJECT_SOURCE_DIR}/ros2 PARENT_SCOPE)
  else()
    set(${out} ${PROJECT_SOURCE_DIR}/third_party/ros2_interfaces PARENT_SCOPE)
  endif()
endfunction()
set(_dds_py ${PROJECT_SOURCE_DIR}/cmake/ros2_dds_idl.py)
find_program(NUDGE_IDLC idlc REQUIRED)
set(_idlc ${NUDGE_IDLC})

set(_all_idl "")
foreach(m IN LISTS NUDGE_ROS2_MSGS)
  string(REPLACE "/" ";" _parts ${m})
  list(GET _parts 0 _pkg)
  list(GET _parts 1 _name)
  _nudge_msg_dir(${_pkg} _src)
  set(_ros_idl ${PROJECT_BINARY_DIR}/ros2_rosidl/${_pkg}/msg/${_name}.idl)
  set(_dds_idl ${NUDGE_ROS2_IDL_DIR}/${_pkg}/msg/${_name}.idl)
  add_custom_command(
    OUTPUT ${_ros_idl} ${_dds_idl}
    COMMAND ${NUDGE_ROSIDL} translate --to idl -o ${PROJECT_BINARY_DIR}/ros2_rosidl/${_pkg} ${_pkg} ${_src}/${_pkg}:msg/${_name}.msg > /dev/null
    COMMAND ${CMAKE_COMMAND} -E make_directory ${NUDGE_ROS2_IDL_DIR}/${_pkg}/msg
    COMMAND ${Python3_EXECUTABLE} ${_dds_py} ${_ros_idl} ${_dds_idl}
    DEPENDS ${_src}/${_pkg}/msg/${_name}.msg ${_dds_py}
    COMMENT "rosidl: ${_pkg}/msg/${_name}" VERBATIM)
  list(APPEND _all_idl ${_dds_idl})
endforeach()

set(_gen_c "")
foreach(m IN LISTS NUDGE_ROS2_MSGS)
  string(REPLACE "/" ";" _parts ${m})
  list(GET _parts 0 _pkg)
  list(GET _parts 1 _name)
  set(_out ${NUDGE_ROS2_GEN_DIR}/${_pkg}/msg)
  add_custom_command(
    OUTPUT ${_out}/${_name}.c ${_out}/${_name}.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_out}
    COMMAND ${_idlc} -x final -I ${NUDGE_ROS2_IDL_DIR} -o ${_out} ${NUDGE_ROS2_IDL_DIR}/${_pkg}/msg/${_name}.idl
    DEPENDS ${_all_idl}
    COMMENT "idlc: ${_pkg}/msg/${_name}" VERBATIM)
  list(APPEND _gen_c ${_out}/${_name}.c)
endforeach()

set(NUDGE_ROS2_ALL_IDL ${_all_idl})
add_custom_target(nudge_ros2_idl DEPENDS ${_all_idl})
nudge_add_module(ros2_msgs SOURCES ${_gen_c} PUBLIC_DEPS CycloneDDS::ddsc)
target_include_directories(nudge_ros2_msgs PUBLIC $<BUILD_INTERFACE:${NUDGE_ROS2_GEN_DIR}>)
