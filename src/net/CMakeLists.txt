# Distributed master/slave over Cyclone DDS (C API + idlc). Skipped when DDS is off or absent.
if(NOT NUDGE_WITH_DDS)
  message(STATUS "nudge: NUDGE_WITH_DDS is OFF, module 'net' skipped")
  return()
endif()
find_package(CycloneDDS QUIET)
find_package(OpenSSL QUIET)
if(NOT CycloneDDS_FOUND)
  message(STATUS "nudge: Cyclone DDS not found (apt install cyclonedds-dev cyclonedds-tools), module 'net' skipped")
  return()
endif()
if(NOT OpenSSL_FOUND)
  message(STATUS "nudge: OpenSSL not found (apt install libssl-dev; DDS Security keys), module 'net' skipped")
  return()
endif()

# The ROS 2 types, generated from .msg files (nudge::ros2_msgs): ROS 2's standard ones and
# nudge's own interface package ros2/nudge_msgs (the link's two streams).
include(NudgeRos2Interfaces)

nudge_add_module(net
  SOURCES link.cpp passivity.cpp nodes.cpp messages.cpp wire.cpp dds_config.cpp dds_endpoints.cpp keys.cpp
          ros2_view_writer.cpp ros2_topics.cpp
  PUBLIC_DEPS nudge::runtime nudge::control Eigen3::Eigen nudge::ros2_msgs
  PRIVATE_DEPS CycloneDDS::ddsc OpenSSL::Crypto)
target_include_directories(nudge_net PRIVATE ${CMAKE_CURRENT_BINARY_DIR})

# The packet-delay helper of tests/netns and the DDS peer of the security tests (in tools/,
# built from here; tests only).
if(NUDGE_BUILD_TESTS)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tools/netdelay ${PROJECT_BINARY_DIR}/tools/netdelay)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tools/ddspeer ${PROJECT_BINARY_DIR}/tools/ddspeer)
endif()
