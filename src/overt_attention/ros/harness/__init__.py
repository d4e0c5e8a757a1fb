"""The D5.3 §6 test harness: drivers for faces and sound, and a test application for the five modes.

It talks to the node only through its public wire interface (``/overtAttention/set_mode``,
``/overtAttention/mode``, the joint states, the robot pose, the face and sound topics), so it tests
any node with that interface: this one, the original C++ node, or a stand-in. The checks are pure
functions of recorded samples (:mod:`.checks`); the ROS parts only record and publish.
"""
