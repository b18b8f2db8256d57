<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>nudge_msgs</name>
  <version>0.1.0</version>
  <description>
    The message types of nudge's master-slave link (/nudge/operator_command and
    /nudge/slave_state). nudge itself generates them from these .msg files without ROS 2;
    build this package in a ROS 2 workspace to echo, record or write the link from ROS 2 tools.
  </description>
  <!-- nudge has no mailing list: report problems on the project's issue tracker. The address
       is RFC 2606's reserved example domain, because package format 3 requires one. -->
  <maintainer email="nudge@example.org">the nudge developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
