# reflex GPIO (linux_side/hw): which lines the robot uses. Read by reflex-rtcheck (chips present?)
# and by the capture/executive hosts that drive GPIO. Chips by name (gpiochip0), label, path
# (/dev/gpiochip0) or number; `gpiodetect` / `gpioinfo` list them. Empty here: no lines used.
gpio:
  # chip: gpiochip0                    # default chip for the entries below
  # obstacle_alarm:                    # high while a hard task sees an obstacle nearer than distance_m
  #   {line: 17, active_low: false, distance_m: 0.5, release_m: 0.55}
  # activity:                          # high from a task's start to its end (logic analyser)
  #   Avoid_Fr: {line: 5}
  #   Avoid_Om: {line: 6}
  # frame_trigger:                     # a camera with `pacing: trigger` takes a frame at each edge (stamped with it)
  #   front: {line: 22, edge: rising}
