"""The simulated Pepper: its plants, the room and the people in it, what its camera, face detector and
microphones perceive, the scenarios, the seeded rooms and the soak run (pybullet, no ROS)."""
