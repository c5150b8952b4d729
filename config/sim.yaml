# Synthetic field world (linux_side/sim): seed, what moves and how, and the camera effects.
# Same seed + same file = the same frames, byte for byte.
sim:
  seed: 7
  field: config/field.yaml          # relative to the working directory
  front_camera: config/cameras/front.yaml
  omni_camera: config/cameras/omni.yaml
  robots: 5                         # other robots (black obstacles), at most 8
  robot_radius: 0.25
  robot_height: 0.7
  robot_speed: 1.2                  # m/s, our robot's top speed
  other_robot_speed: 0.8
  ball_kick_speed: [1.5, 5.0]       # m/s, random kicks
  ball_friction: 0.4                # m/s^2 deceleration
  kick_interval_s: [1.5, 6.0]       # random kicks by "someone else" when nobody is near
effects:
  noise_sigma: 2.0                  # Y/U/V sensor noise (grey levels, 0 = off)
  illumination_gradient: 0.15       # relative brightness change across the image (0 = off)
  vignetting: 0.2                   # relative darkening at the image corners (0 = off)
  motion_blur: false                # horizontal blur from the robot's turn rate
