"""Resolve: camera geometry, the head pose history, each percept turned once into a world direction with the pose of its capture time, and the limits a percept must respect."""
