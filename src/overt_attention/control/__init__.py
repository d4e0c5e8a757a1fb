"""Decide and guard: the controller that runs the active mode and the motion layer each tick, and the one safety envelope every command passes."""
