"""Why the robot looks where it looks: attention events, decision lines, debug images and their rate limit."""
