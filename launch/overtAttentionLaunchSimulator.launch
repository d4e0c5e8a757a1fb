<launch>
  <!-- The simulated Pepper in place of the physical robot: the same topics, the head action and the
       base, on simulation time (/clock). Start the node and the harness with
       overtAttentionLaunchTestHarness.launch (launch_drivers:=true includes this file).
       scenario: a shipped scenario name or a YAML file (empty_room: nobody there, so the harness's
       drivers alone publish faces and voices); initial_robot_*: the robot's start pose in the world. -->
  <arg name="scenario" default="empty_room"/>
  <arg name="initial_robot_x" default="0.0"/>
  <arg name="initial_robot_y" default="0.0"/>
  <arg name="initial_robot_theta" default="0.0"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="config" default="$(find overt_attention)/config/overtAttentionConfiguration.ini"/>
  <param name="/use_sim_time" value="true"/>
  <node pkg="overt_attention" type="pepperSimulator" name="pepperSimulator" output="screen" required="true"
        args="$(arg scenario) --config $(arg config) --real-time-factor $(arg real_time_factor)
              --robot-pose $(arg initial_robot_x) $(arg initial_robot_y) $(arg initial_robot_theta)"/>
</launch>
