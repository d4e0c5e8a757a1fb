name: walker
description: One person walking across in front of the robot at 0.5 m/s, 2 m away, from its right to its left and back, looking at the robot while in front of it.
duration_s: 40
room:
  x_range_m: [-3.0, 4.0]
  y_range_m: [-3.5, 3.5]
  height_m: 2.7
  floor: {texture: wood, colour: [0.60, 0.45, 0.32]}
  walls:
    front: {texture: brick, colour: [0.72, 0.42, 0.32]}
posters:
  - {name: coffee, image: coffee, wall: front, centre_m: [0.0, 1.5], size_m: [0.9, 0.6]}
people:
  - name: amara
    face: astronaut
    height_m: 1.68
    position_m: [2.0, -3.0]
    path: {waypoints_m: [[2.0, 3.0]], speed_m_s: 0.5, start_s: 1.0, repeat: back_and_forth}
    facing: path
    looks_at_robot: [[4.0, 10.0], [16.0, 22.0], [28.0, 34.0]]
    clothes_colour: [0.80, 0.40, 0.10]
robot: {x_m: 0.0, y_m: 0.0, theta_deg: 0.0, head_pitch_deg: -11.46, head_yaw_deg: 0.0}
camera: {name: FrontCamera, width_px: 320, height_px: 240, rate_hz: 15, renderer: auto}
face_detector: {latency_s: 0.1}
sound: {sign: 1}
