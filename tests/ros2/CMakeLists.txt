# The ros2 slave backend (src/ros2) against a ros2_control stand-in process on the
# rosidl-generated types; and (peer/) against an independent ROS 2 client, @foxglove/ros2.
# The ros2 master device against a haptic-driver stand-in participant.
if(NOT TARGET nudge_ros2)
  return()
endif()
find_package(CycloneDDS REQUIRED)  # imported targets are directory-scoped
add_executable(ros2_control_standin ros2_control_standin.cpp)
target_link_libraries(ros2_control_standin PRIVATE nudge::ros2_msgs nudge::net CycloneDDS::ddsc nudge_warnings)
nudge_add_test(nudge_ros2_tests SOURCES test_ros2_slave.cpp DEPS nudge::ros2 nudge::slaves LABELS ros2)
add_dependencies(nudge_ros2_tests ros2_control_standin)
target_compile_definitions(nudge_ros2_tests PRIVATE NUDGE_ROS2_STANDIN="$<TARGET_FILE:ros2_control_standin>")
# The ros2 master device against a haptic-driver stand-in (its own DDS participant on the
# generated types). Its own executable: support/alloc_counter.hpp goes in one file per program.
if(TARGET nudge_devices)
  add_executable(haptic_driver_standin haptic_driver_standin.cpp)
  target_link_libraries(haptic_driver_standin PRIVATE nudge::ros2_msgs nudge::net CycloneDDS::ddsc nudge_warnings)
  nudge_add_test(nudge_ros2_device_tests SOURCES test_ros2_device.cpp
                 DEPS nudge::ros2 nudge::devices nudge::ros2_msgs CycloneDDS::ddsc LABELS ros2)
  add_dependencies(nudge_ros2_device_tests haptic_driver_standin)
  target_compile_definitions(nudge_ros2_device_tests PRIVATE NUDGE_HAPTIC_STANDIN="$<TARGET_FILE:haptic_driver_standin>")
  add_dependencies(nudge_ros2_tests nudge_ros2_device_tests)  # `ninja nudge_ros2_tests` builds both
endif()

# The ros2 object pose source against a tracker stand-in (its own DDS participant). Its own
# executable: support/alloc_counter.hpp goes in one file per program.
nudge_add_test(nudge_ros2_object_tests SOURCES test_ros2_object_source.cpp
               DEPS nudge::ros2 nudge::ros2_msgs CycloneDDS::ddsc LABELS ros2)
add_dependencies(nudge_ros2_tests nudge_ros2_object_tests)  # `ninja nudge_ros2_tests` builds it too

# The whole loop on the ros2 master device: `nudge loop --device ros2` against the stand-in.
if(TARGET nudge AND TARGET haptic_driver_standin)
  add_test(NAME ros2_loop_device
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/loop_device.sh $<TARGET_FILE:nudge> $<TARGET_FILE:haptic_driver_standin>)
  set_tests_properties(ros2_loop_device PROPERTIES LABELS ros2 TIMEOUT 90)
endif()

# The whole loop with the ros2 object source: `nudge loop --object-source ros2` against the
# stand-in publishing as a tracker.
if(TARGET nudge AND TARGET haptic_driver_standin)
  add_test(NAME ros2_loop_object
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/loop_object.sh $<TARGET_FILE:nudge> $<TARGET_FILE:haptic_driver_standin>)
  set_tests_properties(ros2_loop_object PROPERTIES LABELS ros2 TIMEOUT 90)
  add_test(NAME ros2_slave_object
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slave_object.sh $<TARGET_FILE:nudge> $<TARGET_FILE:haptic_driver_standin>)
  set_tests_properties(ros2_slave_object PROPERTIES LABELS ros2 TIMEOUT 90)
endif()

# The independent ROS 2 client (@foxglove/ros2, npm folder tests/ros2/peer) in a private
# network namespace: root only (skipped with 77 otherwise), like tests/netns.
if(TARGET nudge)
  add_test(NAME ros2_foxglove_peer
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/peer_netns.sh $<TARGET_FILE:nudge> $<TARGET_FILE:ros2_control_standin>
                   ${CMAKE_CURRENT_SOURCE_DIR}/peer ${PROJECT_SOURCE_DIR}/third_party/ros2_interfaces)
  set_tests_properties(ros2_foxglove_peer PROPERTIES LABELS "netns;ros2" SKIP_RETURN_CODE 77 TIMEOUT 60)
endif()

# `nudge slave`'s own ROS 2 topics (/tf, /tf_static, /robot_description, /nudge/guidance)
# and the link's two streams (decoded with ros2/nudge_msgs) seen by the same independent
# client in a private network namespace: root only.
if(TARGET nudge)
  add_test(NAME ros2_slave_topics_peer
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slave_peer_netns.sh $<TARGET_FILE:nudge>
                   ${CMAKE_CURRENT_SOURCE_DIR}/peer ${PROJECT_SOURCE_DIR}/third_party/ros2_interfaces:${PROJECT_SOURCE_DIR}/ros2
                   ${PROJECT_SOURCE_DIR}/robots/ur5_robot.urdf)
  set_tests_properties(ros2_slave_topics_peer PROPERTIES LABELS "netns;ros2" SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()

# `nudge loop --ros2-topics` seen by the same independent client in a private network
# namespace: root only.
if(TARGET nudge)
  add_test(NAME ros2_loop_topics_peer
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/loop_peer_netns.sh $<TARGET_FILE:nudge>
                   ${CMAKE_CURRENT_SOURCE_DIR}/peer ${PROJECT_SOURCE_DIR}/third_party/ros2_interfaces)
  set_tests_properties(ros2_loop_topics_peer PROPERTIES LABELS "netns;ros2" SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()

# ros2/nudge_msgs as a ROS 2 workspace would build it: package.xml and CMakeLists.txt agree
# with msg/ and with the packages the messages use.
add_test(NAME ros2_nudge_msgs_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/nudge_msgs_package.sh ${PROJECT_SOURCE_DIR}/ros2/nudge_msgs)
set_tests_properties(ros2_nudge_msgs_package PROPERTIES LABELS ros2 TIMEOUT 30)
