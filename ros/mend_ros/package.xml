<?xml version="1.0"?>
<package format="2">
  <name>mend_ros</name>
  <version>0.1.0</version>
  <description>
    mend's run loop (monitor environment assumptions, relax, repair with new
    skills, resynthesize: Meng and Kress-Gazit, CASE 2024) on a ROS 1 robot:
    poses from topics or tf, skills through move_base and pick/place action
    servers. Needs the `mend` Python package.
  </description>
  <maintainer email="mend@example.invalid">mend</maintainer>
  <license>MIT</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <build_depend>actionlib_msgs</build_depend>
  <build_depend>geometry_msgs</build_depend>
  <build_depend>std_msgs</build_depend>
  <build_depend>rospy</build_depend>
  <build_export_depend>actionlib_msgs</build_export_depend>
  <build_export_depend>geometry_msgs</build_export_depend>
  <build_export_depend>std_msgs</build_export_depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>actionlib_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>move_base_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
</package>
