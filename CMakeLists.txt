# The overt_attention catkin package: messages, service, the Python package and its entry points.
# Build in a workspace with `catkin_make` (see README, "Install in a catkin workspace").
cmake_minimum_required(VERSION 3.0.2)
project(overt_attention)

find_package(catkin REQUIRED COMPONENTS
  message_generation std_msgs geometry_msgs sensor_msgs trajectory_msgs actionlib_msgs)

# src/overt_attention through setup.py; in the devel space it is used in place.
catkin_python_setup()

add_message_files(DIRECTORY msg FILES AttentionEvent.msg Status.msg TickTrace.msg face_detection_msg_file.msg)
add_service_files(DIRECTORY srv FILES setMode.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs sensor_msgs trajectory_msgs actionlib_msgs)

catkin_install_python(PROGRAMS
  scripts/overtAttention scripts/overtAttentionDriver scripts/overtAttentionTestApplication
  scripts/overtAttentionTestDriver scripts/overtAttentionStandinNode scripts/pepperSimulator
  scripts/standinRobot
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config data launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
