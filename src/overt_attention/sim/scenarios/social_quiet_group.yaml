name: social_quiet_group
description: Three people 1.3 to 1.8 m away in front of the robot, nobody speaks; habituation moves attention between them.
duration_s: 30
room:
  x_range_m: [-3.0, 4.0]
  y_range_m: [-3.0, 3.0]
  height_m: 2.7
  floor: {texture: tiles, colour: [0.80, 0.78, 0.74]}
  walls:
    front: {texture: brick, colour: [0.72, 0.42, 0.32]}
people:
  - name: amara
    face: astronaut
    height_m: 1.68
    position_m: [1.3, 0.45]
    facing: robot
    looks_at_robot: always
    clothes_colour: [0.80, 0.40, 0.10]
  - name: grace
    face: grace_hopper
    height_m: 1.60
    position_m: [1.8, 0.0]
    facing: robot
    looks_at_robot: always
    clothes_colour: [0.10, 0.12, 0.30]
  - name: kofi
    face: "lfw:12"
    height_m: 1.80
    position_m: [1.5, -0.55]
    facing: robot
    looks_at_robot: always
    clothes_colour: [0.20, 0.50, 0.25]
robot: {x_m: 0.0, y_m: 0.0, theta_deg: 0.0, head_pitch_deg: -11.46, head_yaw_deg: 0.0}
camera: {name: FrontCamera, width_px: 320, height_px: 240, rate_hz: 15, renderer: auto}
face_detector: {latency_s: 0.1, centroid_noise_px: 1.0, miss_rate: 0.05}
sound: {sign: -1}
