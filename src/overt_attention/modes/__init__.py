"""Decide: the five modes, each a small state machine from world targets to one gaze request, and the
registry that names them."""
