"""The ROS1 shell and the programs that speak ROS: the node, its conversions, head goals, diagnostics and
explanation topics, the tick trace, the simulator node, the stand-in robot, the demo, record, replay,
the live view and the D5.3 test harness. The only package that imports rospy."""
