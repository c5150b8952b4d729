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
# What a real camera adds. Every effect has a switch (0 / false = off) and a scale: these are the
# realistic levels (reflex-vision-eval --sweep runs each alone and all together with noise 0..16).
effects:
  noise_sigma: 4.0                  # Y/U/V sensor noise, grey levels (chroma 3/4 of it; 0 = off)
  chroma_specks: 0.002              # fraction of pixel pairs with a chroma impulse (demosaicing specks)
  illumination_gradient: 0.15       # relative brightness change across the image
  vignetting: 0.2                   # relative darkening at the image corners
  exposure: 1.0                     # brightness gain (above 1 saturates highlights)
  exposure_ms: 10                   # exposure time (motion blur integrates over it)
  motion_blur: 1.0                  # blur from the robot's turn during the exposure (0 = off)
  white_balance_shift: 0.08         # colour cast: red gain 1 + s, blue gain 1 - s
  ball_shading: 1.0                 # lit top, shadowed bottom of the ball (overhead lights)
  specular: 1.0                     # highlights on the ball
  ball_texture: 1.0                 # seams and logos on the ball
  shadows: 1.0                      # soft shadows under robots and the ball
  carpet_variation: 1.0             # carpet colour variation and the seams between its rolls
  self_body: 1.0                    # our own bumper (front), body and mirror supports (omni)
  clutter: 1.0                      # bags, shoes, chairs, a cone on the hall floor beyond the carpet
  colour_range: studio              # of the frames: studio (what V4L2 cameras deliver) | full
