# nudge in the ROS 2 ecosystem (docs/ros2.md): a ros2_control arm as a slave, a haptic device
# driver as a master device and a tracker as the object pose source, on the ROS 2 types
# generated from ROS 2's own .msg files (nudge::ros2_msgs, cmake/NudgeRos2Interfaces.cmake),
# over the Cyclone DDS of nudge::net. Needs net (and so Cyclone DDS); skipped without it.
if(NOT TARGET nudge_net)
  message(STATUS "nudge: module 'ros2' skipped (needs module 'net': Cyclone DDS)")
  return()
endif()
find_package(CycloneDDS REQUIRED)  # imported targets are directory-scoped
find_package(Threads REQUIRED)
nudge_add_module(ros2
  SOURCES ros2_slave.cpp ros2_device.cpp ros2_object_source.cpp
  PUBLIC_DEPS nudge::hw nudge::net
  PRIVATE_DEPS nudge::ros2_msgs CycloneDDS::ddsc Threads::Threads)
# net's internal CDR conversion (wire.hpp: XCDR1 only, see there).
target_include_directories(nudge_ros2 PRIVATE ${PROJECT_SOURCE_DIR}/src/net ${PROJECT_BINARY_DIR}/src/net)
