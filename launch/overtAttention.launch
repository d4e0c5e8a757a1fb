<launch>
  <!-- The overtAttention node. config: the configuration file; platform: robot or simulator. -->
  <arg name="config" default="$(find overt_attention)/config/overtAttentionConfiguration.ini"/>
  <arg name="platform" default="robot"/>
  <!-- respawn: the node exits with code 3 when the ROS master is restarted under it (4 when its
       control loop stayed stalled); a new node registers. Its private parameters are given as
       arguments (_name:=value), not <param>: roslaunch sets <param> once, on the first master, and
       a node respawned for a new master would start without them. -->
  <node pkg="overt_attention" type="overtAttention" name="overtAttention" output="screen" respawn="true"
        respawn_delay="2" args="_config:=$(arg config) _platform:=$(arg platform)"/>
</launch>
