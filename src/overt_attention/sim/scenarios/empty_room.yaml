name: empty_room
description: A furnished room with nobody in it. Nothing to detect; saliency sees posters and objects.
duration_s: 30
room:
  x_range_m: [-3.0, 4.0]
  y_range_m: [-3.0, 3.0]
  height_m: 2.7
  floor: {texture: wood, colour: [0.60, 0.45, 0.32]}
  walls:
    front: {texture: plaster, colour: [0.86, 0.84, 0.78]}
    back: {texture: plaster, colour: [0.86, 0.84, 0.78]}
    left: {texture: stripes, colour: [0.80, 0.85, 0.90]}
    right: {texture: plaster, colour: [0.86, 0.84, 0.78]}
objects:
  - {name: red_cube, shape: box, size_m: [0.4, 0.4, 0.4], position_m: [3.3, 1.8, 0.2], colour: [0.85, 0.10, 0.10]}
posters:
  - {name: coffee, image: coffee, wall: front, centre_m: [-1.2, 1.5], size_m: [0.9, 0.6]}
robot: {x_m: 0.0, y_m: 0.0, theta_deg: 0.0, head_pitch_deg: -11.46, head_yaw_deg: 0.0}
camera: {name: FrontCamera, width_px: 320, height_px: 240, rate_hz: 15, renderer: auto}
face_detector: {latency_s: 0.1}
sound: {sign: 1}
