name: person_behind
description: >
  One person at 135 degrees (behind-left), 1.8 m away, looking at the robot and speaking from
  3 s on. The camera cannot see them from the start pose; the two microphones hear the voice
  mirrored to the front (45 degrees left), as the real sound node would.
duration_s: 60
room:
  x_range_m: [-3.5, 3.5]
  y_range_m: [-3.5, 3.5]
  height_m: 2.7
  floor: {texture: wood, colour: [0.60, 0.45, 0.32]}
  walls:
    back: {texture: stripes, colour: [0.85, 0.80, 0.70]}
posters:
  - {name: logo, image: logo, wall: front, centre_m: [0.0, 1.5], size_m: [0.7, 0.7]}
people:
  - name: amara
    face: astronaut
    height_m: 1.68
    position_m: [-1.2728, 1.2728]
    facing: robot
    looks_at_robot: always
    speaks: [[3.0, 12.0], [20.0, 40.0]]
    clothes_colour: [0.80, 0.40, 0.10]
robot: {x_m: 0.0, y_m: 0.0, theta_deg: 0.0, head_pitch_deg: -11.46, head_yaw_deg: 0.0}
camera: {name: FrontCamera, width_px: 320, height_px: 240, rate_hz: 15, renderer: auto}
face_detector: {latency_s: 0.1}
sound: {sign: 1, noise_deg: 3.0, front_back_ambiguity: true}
