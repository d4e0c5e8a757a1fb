<launch>
  <!-- The node with the stand-in robot, for trying the node without Pepper. -->
  <arg name="config" default="$(find overt_attention)/config/overtAttentionConfiguration.ini"/>
  <node pkg="overt_attention" type="standinRobot" name="standinRobot" output="screen"
        args="--config $(arg config)"/>
  <include file="$(find overt_attention)/launch/overtAttention.launch">
    <arg name="config" value="$(arg config)"/>
  </include>
</launch>
