<?xml version="1.0"?>
<package format="2">
  <name>overt_attention</name>
  <version>0.1.0</version>
  <description>
    Overt attention for the Pepper social robot (CSSR4Africa D5.3): the overtAttention node decides
    where the robot looks (social, scanning, seeking, location, disabled) and moves its head and
    base there smoothly, inside Pepper's limits.
  </description>
  <maintainer email="cssr4africa@example.org">CSSR4Africa overt-attention team</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>trajectory_msgs</depend>
  <depend>actionlib_msgs</depend>
  <exec_depend>control_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <!-- Python packages with rosdep keys. numpy and OpenCV need newer releases than Ubuntu 20.04
       ships (numpy >= 1.24, OpenCV's contrib saliency module): the README installs them with pip. -->
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
</package>
