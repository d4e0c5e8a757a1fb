<launch>
  <!-- The simulated Pepper in a scenario and the overtAttention node on simulation time (/clock).
       scenario: a shipped scenario name or a YAML file; real_time_factor: 0 runs as fast as possible. -->
  <arg name="scenario" default="group_of_three"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="config" default="$(find overt_attention)/config/overtAttentionConfiguration.ini"/>
  <param name="/use_sim_time" value="true"/>
  <node pkg="overt_attention" type="pepperSimulator" name="pepperSimulator" output="screen" required="true"
        args="$(arg scenario) --config $(arg config) --real-time-factor $(arg real_time_factor)"/>
  <include file="$(find overt_attention)/launch/overtAttention.launch">
    <arg name="config" value="$(arg config)"/>
    <arg name="platform" value="simulator"/>
  </include>
</launch>
