<launch>
  <!-- The overtAttention node. config: the configuration file; platform: robot or simulator. -->
  <arg name="config" default="$(find overt_attention)/config/overtAttentionConfiguration.ini"/>
  <arg name="platform" default="robot"/>
  <!-- respawn: the node exits with code 3 when the ROS master is restarted under it; a new node registers. -->
  <node pkg="overt_attention" type="overtAttention" name="overtAttention" output="screen" respawn="true"
        respawn_delay="2">
    <param name="config" value="$(arg config)"/>
    <param name="platform" value="$(arg platform)"/>
  </node>
</launch>
