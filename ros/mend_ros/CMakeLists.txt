cmake_minimum_required(VERSION 3.0.2)
project(mend_ros)

# In a catkin workspace the action and service types are generated here;
# without one (Debian's ROS packages, the tests) mend_ros.msggen generates
# the same classes with the same tools at node start.
find_package(catkin REQUIRED COMPONENTS
  actionlib_msgs geometry_msgs message_generation rospy std_msgs)

catkin_python_setup()

add_action_files(DIRECTORY action FILES Manipulation.action)
add_service_files(DIRECTORY srv FILES Feasible.srv)
generate_messages(DEPENDENCIES actionlib_msgs geometry_msgs std_msgs)

catkin_package(CATKIN_DEPENDS actionlib_msgs geometry_msgs message_runtime std_msgs)

catkin_install_python(PROGRAMS scripts/mend_node.py scripts/fake_robot.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY action config launch srv DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
