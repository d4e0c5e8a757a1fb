<launch>
  <!-- The physical Pepper: naoqi_driver (joint states, cameras, odometry) and the DCM bring-up (the
       head's follow_joint_trajectory action and the base). Both packages come from the CSSR4Africa
       workspace; when one is missing, roslaunch stops with "Resource not found: <package>".
       robot_ip: the robot's address; roscore_ip: this computer's address as the robot reaches it;
       network_interface: this computer's interface toward the robot (e.g. wlp0s20f3). -->
  <arg name="robot_ip" default="172.29.111.230"/>
  <arg name="roscore_ip" default="127.0.0.1"/>
  <arg name="network_interface" default="wlp0s20f3"/>
  <arg name="namespace" default="naoqi_driver"/>

  <include file="$(find naoqi_driver)/launch/naoqi_driver.launch">
    <arg name="nao_ip" value="$(arg robot_ip)"/>
    <arg name="roscore_ip" value="$(arg roscore_ip)"/>
    <arg name="network_interface" value="$(arg network_interface)"/>
    <arg name="namespace" value="$(arg namespace)"/>
  </include>
  <include file="$(find pepper_dcm_bringup)/launch/pepper_bringup.launch">
    <arg name="robot_ip" value="$(arg robot_ip)"/>
    <arg name="roscore_ip" value="$(arg roscore_ip)"/>
    <arg name="network_interface" value="$(arg network_interface)"/>
  </include>
</launch>
