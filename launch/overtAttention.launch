<launch>
  <!-- The overtAttention node. config: the configuration file; platform: robot or simulator. -->
  <arg name="config" default="$(find overt_attention)/config/overtAttentionConfiguration.ini"/>
  <arg name="platform" default="robot"/>
  <node pkg="overt_attention" type="overtAttention" name="overtAttention" output="screen" required="true">
    <param name="config" value="$(arg config)"/>
    <param name="platform" value="$(arg platform)"/>
  </node>
</launch>
