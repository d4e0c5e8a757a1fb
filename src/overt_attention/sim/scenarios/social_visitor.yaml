name: social_visitor
description: One visitor 1.5 m away, 15 degrees to the robot's left, who looks at the robot from 3 s on (social mode reports an engaged visitor).
duration_s: 20
room:
  x_range_m: [-3.0, 4.0]
  y_range_m: [-3.0, 3.0]
  height_m: 2.7
  floor: {texture: wood, colour: [0.60, 0.45, 0.32]}
  walls:
    front: {texture: brick, colour: [0.72, 0.42, 0.32]}
people:
  - name: amara
    face: astronaut
    height_m: 1.68
    position_m: [1.45, 0.39]
    facing: robot
    looks_at_robot: [[3.0, 20.0]]
    clothes_colour: [0.80, 0.40, 0.10]
robot: {x_m: 0.0, y_m: 0.0, theta_deg: 0.0, head_pitch_deg: -11.46, head_yaw_deg: 0.0}
camera: {name: FrontCamera, width_px: 320, height_px: 240, rate_hz: 15, renderer: auto}
face_detector: {latency_s: 0.1, centroid_noise_px: 1.0}
sound: {sign: -1}
