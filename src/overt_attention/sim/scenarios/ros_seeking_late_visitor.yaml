name: ros_seeking_late_visitor
description: >
  seeking_far_person, then a second chance that must not count: one person 3 m away at 45 degrees
  (front, left) looking at the robot all the time (mutual gaze beyond the 2 m engagement radius,
  so seeking fails), who from 32 s on walks to 1.4 m straight ahead of the robot's start heading,
  still looking at it: a qualifying face after the failure has been reported.
duration_s: 45
room:
  x_range_m: [-3.5, 3.5]
  y_range_m: [-3.5, 3.5]
  height_m: 2.7
  floor: {texture: wood, colour: [0.60, 0.45, 0.32]}
people:
  - name: amara
    face: astronaut
    height_m: 1.68
    position_m: [2.1213, 2.1213]
    path: {waypoints_m: [[1.4, 0.0]], speed_m_s: 0.8, start_s: 32.0, repeat: once}
    facing: robot
    looks_at_robot: always
    clothes_colour: [0.80, 0.40, 0.10]
robot: {x_m: 0.0, y_m: 0.0, theta_deg: 0.0, head_pitch_deg: -11.46, head_yaw_deg: 0.0}
camera: {name: FrontCamera, width_px: 320, height_px: 240, rate_hz: 15, renderer: auto}
face_detector: {latency_s: 0.1}
sound: {sign: 1}
