name: social_voice_only
description: >
  One person 2.2 m away, 35 degrees to the robot's left, turned away from the robot (the face
  detector never sees the face), who says one short thing (a single voice burst, 2.0-2.6 s). The
  design's case 3: the head turns toward the voice and stays; the base does not move.
duration_s: 20
room:
  x_range_m: [-3.0, 4.0]
  y_range_m: [-3.0, 3.5]
  height_m: 2.7
  floor: {texture: wood, colour: [0.60, 0.45, 0.32]}
  walls:
    front: {texture: brick, colour: [0.72, 0.42, 0.32]}
people:
  - name: kwame
    face: astronaut
    height_m: 1.72
    position_m: [1.8021, 1.2619]
    facing: 35.0
    looks_at_robot: []
    speaks: [[2.0, 2.6]]
    clothes_colour: [0.20, 0.35, 0.60]
robot: {x_m: 0.0, y_m: 0.0, theta_deg: 0.0, head_pitch_deg: -11.46, head_yaw_deg: 0.0}
camera: {name: FrontCamera, width_px: 320, height_px: 240, rate_hz: 15, renderer: auto}
face_detector: {latency_s: 0.1}
sound: {sign: 1, noise_deg: 1.0, front_back_ambiguity: true}
