name: busy_room
description: A room full of things to look at (for scanning), with coloured objects, posters on every wall and three people, two of them walking.
duration_s: 60
room:
  x_range_m: [-4.0, 4.0]
  y_range_m: [-3.5, 3.5]
  height_m: 2.8
  floor: {texture: tiles, colour: [0.75, 0.75, 0.72]}
  walls:
    front: {texture: brick, colour: [0.72, 0.42, 0.32]}
    back: {texture: plaster, colour: [0.86, 0.84, 0.78]}
    left: {texture: stripes, colour: [0.75, 0.85, 0.90]}
    right: {texture: plaster, colour: [0.90, 0.86, 0.70]}
objects:
  - {name: red_cube, shape: box, size_m: [0.4, 0.4, 0.4], position_m: [3.2, 1.5, 0.2], colour: [0.85, 0.10, 0.10]}
  - {name: yellow_drum, shape: cylinder, radius_m: 0.25, height_m: 0.9, position_m: [2.5, -2.4, 0.45], colour: [0.95, 0.80, 0.10]}
  - {name: blue_ball, shape: sphere, radius_m: 0.2, position_m: [-2.0, 2.6, 1.0], colour: [0.10, 0.25, 0.90]}
  - {name: green_cabinet, shape: box, size_m: [0.5, 1.0, 1.2], position_m: [-3.4, -1.5, 0.6], colour: [0.10, 0.55, 0.25]}
  - {name: magenta_lamp, shape: sphere, radius_m: 0.15, position_m: [3.5, -0.5, 1.9], colour: [0.90, 0.15, 0.75]}
posters:
  - {name: coffee, image: coffee, wall: front, centre_m: [-1.5, 1.5], size_m: [0.9, 0.6]}
  - {name: hubble, image: hubble_deep_field, wall: front, centre_m: [1.8, 1.7], size_m: [0.8, 0.8]}
  - {name: colour_bars, image: colour_bars, wall: left, centre_m: [1.0, 1.5], size_m: [1.0, 0.6]}
  - {name: chelsea, image: chelsea, wall: right, centre_m: [0.5, 1.4], size_m: [0.8, 0.6]}
  - {name: checkerboard, image: checkerboard, wall: back, centre_m: [1.0, 1.5], size_m: [0.7, 0.7]}
  - {name: rocket, image: rocket, wall: left, centre_m: [-2.0, 1.6], size_m: [0.6, 0.8]}
people:
  - name: amara
    face: astronaut
    height_m: 1.68
    position_m: [2.5, 0.8]
    facing: robot
    looks_at_robot: [[5.0, 15.0], [30.0, 45.0]]
    speaks: [[8.0, 12.0]]
    clothes_colour: [0.80, 0.40, 0.10]
  - name: grace
    face: grace_hopper
    height_m: 1.60
    position_m: [1.5, -2.5]
    path: {waypoints_m: [[1.5, 2.5]], speed_m_s: 0.4, start_s: 2.0, repeat: back_and_forth}
    facing: path
    looks_at_robot: [[20.0, 26.0]]
    clothes_colour: [0.10, 0.12, 0.30]
  - name: kofi
    face: "lfw:30"
    height_m: 1.78
    position_m: [-2.5, -2.5]
    path: {waypoints_m: [[-2.5, 2.5], [-1.0, 2.5]], speed_m_s: 0.6, start_s: 0.0, repeat: loop}
    facing: path
    speaks: [[35.0, 40.0]]
    clothes_colour: [0.20, 0.50, 0.25]
robot: {x_m: 0.0, y_m: 0.0, theta_deg: 0.0, head_pitch_deg: -11.46, head_yaw_deg: 0.0}
camera: {name: FrontCamera, width_px: 320, height_px: 240, rate_hz: 15, renderer: auto}
face_detector: {latency_s: 0.1, centroid_noise_px: 1.0, miss_rate: 0.05}
sound: {sign: 1, noise_deg: 3.0}
