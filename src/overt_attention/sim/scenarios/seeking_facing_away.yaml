name: seeking_facing_away
description: >
  One person 1.5 m away at -120 degrees (behind, right), face turned 50 degrees away from the
  robot and never looking at it: the face is detected, mutual gaze never. Seeking must fail.
duration_s: 40
room:
  x_range_m: [-3.5, 3.5]
  y_range_m: [-3.5, 3.5]
  height_m: 2.7
  floor: {texture: wood, colour: [0.60, 0.45, 0.32]}
people:
  - name: kofi
    face: grace_hopper
    height_m: 1.72
    position_m: [-0.75, -1.2990]
    facing: 110
    looks_at_robot: never
    clothes_colour: [0.20, 0.50, 0.30]
robot: {x_m: 0.0, y_m: 0.0, theta_deg: 0.0, head_pitch_deg: -11.46, head_yaw_deg: 0.0}
camera: {name: FrontCamera, width_px: 320, height_px: 240, rate_hz: 15, renderer: auto}
face_detector: {latency_s: 0.1}
sound: {sign: 1}
