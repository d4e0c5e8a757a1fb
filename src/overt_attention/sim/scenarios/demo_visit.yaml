name: demo_visit
description: The demo's visit - three people in a loose semicircle within 2 m of the robot, not looking at it at first; grace looks from 6 s (scanning finds a visitor, seeking meets her gaze), kofi on the right speaks from 10 s and looks at the robot from 12 s (social engages him).
duration_s: 40
room:
  x_range_m: [-3.0, 4.5]
  y_range_m: [-3.0, 3.0]
  height_m: 2.7
  floor: {texture: tiles, colour: [0.80, 0.78, 0.74]}
  walls:
    front: {texture: brick, colour: [0.72, 0.42, 0.32]}
    left: {texture: plaster, colour: [0.86, 0.84, 0.78]}
    right: {texture: plaster, colour: [0.86, 0.84, 0.78]}
posters:
  - {name: rocket, image: rocket, wall: front, centre_m: [-2.6, 1.7], size_m: [0.6, 0.8]}
people:
  - name: amara
    face: astronaut
    height_m: 1.68
    position_m: [1.6, 0.75]
    facing: robot
    looks_at_robot: [[18.0, 40.0]]
    clothes_colour: [0.80, 0.40, 0.10]
  - name: grace
    face: grace_hopper
    height_m: 1.60
    position_m: [1.85, 0.0]
    facing: robot
    looks_at_robot: [[6.0, 14.0], [24.0, 32.0]]
    clothes_colour: [0.10, 0.12, 0.30]
  - name: kofi
    face: "lfw:12"
    height_m: 1.80
    position_m: [1.6, -0.75]
    facing: robot
    looks_at_robot: [[12.0, 40.0]]
    speaks: [[10.0, 16.0], [19.0, 26.0], [29.0, 36.0]]
    clothes_colour: [0.20, 0.50, 0.25]
robot: {x_m: 0.0, y_m: 0.0, theta_deg: 0.0, head_pitch_deg: -11.46, head_yaw_deg: 0.0}
camera: {name: FrontCamera, width_px: 320, height_px: 240, rate_hz: 15, renderer: auto}
face_detector: {latency_s: 0.1, centroid_noise_px: 1.0, miss_rate: 0.05}
sound: {sign: 1, noise_deg: 3.0}
