name: one_person
description: One person standing 2 m in front of the robot, slightly to its left, looking at it.
duration_s: 30
room:
  x_range_m: [-3.0, 4.0]
  y_range_m: [-3.0, 3.0]
  height_m: 2.7
  floor: {texture: wood, colour: [0.60, 0.45, 0.32]}
  walls:
    front: {texture: plaster, colour: [0.86, 0.84, 0.78]}
objects:
  - {name: green_box, shape: box, size_m: [0.5, 0.4, 0.7], position_m: [3.2, -1.6, 0.35], colour: [0.10, 0.60, 0.20]}
posters:
  - {name: chelsea, image: chelsea, wall: front, centre_m: [1.6, 1.5], size_m: [0.8, 0.6]}
people:
  - name: amara
    face: astronaut
    height_m: 1.68
    position_m: [2.0, 0.3]
    facing: robot
    looks_at_robot: always
    speaks: [[2.0, 5.0], [12.0, 15.0]]
    clothes_colour: [0.80, 0.40, 0.10]
robot: {x_m: 0.0, y_m: 0.0, theta_deg: 0.0, head_pitch_deg: -11.46, head_yaw_deg: 0.0}
camera: {name: FrontCamera, width_px: 320, height_px: 240, rate_hz: 15, renderer: auto}
face_detector: {latency_s: 0.1, mutual_gaze_angle_deg: 10}
sound: {sign: 1, noise_deg: 3.0}
