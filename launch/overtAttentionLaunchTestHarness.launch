<launch>
  <!-- The D5.3 test harness: the overtAttention node, its inputs and the test application.
       launch_drivers:=true  the face and sound drivers and the simulated robot stand in
                             (overtAttentionLaunchSimulator.launch);
       launch_drivers:=false the real perception nodes (faceDetection, soundDetection) and the robot
                             (overtAttentionLaunchRobot.launch) are expected; the pose comes from the
                             overtAttentionDriver (odometry + the initial pose below).
       launch_test:=true     run the modes selected in test_config and write the report, then stop;
       launch_test:=false    only the node and its inputs, for tests of your own.
       initial_robot_x/y (m), initial_robot_theta (deg): the robot's pose in the world frame.
       driver_mode: scripted (what each mode's check needs) or random (the design's drivers);
       driver_args: more options of the drivers, e.g. no-faces or a seed (see overtAttentionTestDriver -h). -->
  <arg name="launch_drivers" default="true"/>
  <arg name="launch_test" default="true"/>
  <arg name="initial_robot_x" default="0.0"/>
  <arg name="initial_robot_y" default="0.0"/>
  <arg name="initial_robot_theta" default="0.0"/>
  <arg name="driver_mode" default="scripted"/>
  <arg name="driver_args" default=""/>
  <arg name="config" default="$(find overt_attention)/config/overtAttentionConfiguration.ini"/>
  <arg name="test_config" default="$(find overt_attention)/config/overtAttentionTestConfiguration.ini"/>
  <arg name="report" default="$(find overt_attention)/data/overtAttentionTestOutput.dat"/>
  <arg name="platform" value="simulator" if="$(arg launch_drivers)"/>
  <arg name="platform" value="robot" unless="$(arg launch_drivers)"/>

  <group if="$(arg launch_drivers)">
    <include file="$(find overt_attention)/launch/overtAttentionLaunchSimulator.launch">
      <arg name="config" value="$(arg config)"/>
      <arg name="initial_robot_x" value="$(arg initial_robot_x)"/>
      <arg name="initial_robot_y" value="$(arg initial_robot_y)"/>
      <arg name="initial_robot_theta" value="$(arg initial_robot_theta)"/>
    </include>
    <node pkg="overt_attention" type="overtAttentionTestDriver" name="overtAttentionTestDriver" output="screen"
          args="--mode $(arg driver_mode) --config $(arg config) $(arg driver_args)"/>
  </group>
  <group unless="$(arg launch_drivers)">
    <node pkg="overt_attention" type="overtAttentionDriver" name="overtAttentionDriver" output="screen">
      <param name="initial_robot_x" value="$(arg initial_robot_x)"/>
      <param name="initial_robot_y" value="$(arg initial_robot_y)"/>
      <param name="initial_robot_theta" value="$(arg initial_robot_theta)"/>
    </node>
  </group>

  <include file="$(find overt_attention)/launch/overtAttention.launch">
    <arg name="config" value="$(arg config)"/>
    <arg name="platform" value="$(arg platform)"/>
  </include>

  <node if="$(arg launch_test)" pkg="overt_attention" type="overtAttentionTestApplication"
        name="overtAttentionTestApplication" output="screen" required="true"
        args="--test-config $(arg test_config) --report $(arg report) --config $(arg config)"/>
</launch>
