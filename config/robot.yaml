# reflex robot configuration: cameras, the vision process table, policies.
# Read by reflex-vision (--config) and validated before anything starts; errors name file:line: key.
# Times are in milliseconds. The process table is DESIGN.md's (the paper's Table 2).

instance: reflex          # shared-memory name prefix: /reflex.pipeline, /reflex.frames.front, ...
agent: robot1             # RTDB agent this robot writes as (config/rtdb.conf AGENTS)
architecture: modular     # modular (the paper's section 4) | monolithic (Frontvision/Omnivision)

cameras:
  front:                  # ~80 cm high, ~106 deg lens, looking forward
    source: synthetic     # synthetic | raw (path: recording dir) | video (path: file) | v4l2 (path: /dev/videoN)
    width: 320
    height: 240
    fps: 20
    pool_slots: 0         # frame pool slots; 0 = readers + 2, the bound at which the writer never waits
    calibration: config/cameras/front.yaml   # OpenCV calibration file + pose (linux_side/geometry)
    # capture_wcet_ms: 1   # the capture process's cost per frame, for the analysis (absent: measured at start-up)
    # pacing: timer        # timer (the frame rate) | trigger: a frame at each edge of gpio.frame_trigger.front, stamped with the edge
    # controls: {exposure: 300, gain: 10, white_balance: 4500, brightness: 128}   # v4l2: set at start, read back
  omni:                   # looking at the floor, ~1 m around the robot
    source: synthetic
    width: 320
    height: 240
    fps: 20
    calibration: config/cameras/omni.yaml

colours: config/colours.yaml
rtdb:
  conf: config/rtdb.conf

sim:
  config: config/sim.yaml # the synthetic field (field, camera calibrations, what moves)
  seed: 7                 # deterministic for a seed (0: the seed of config/sim.yaml)

# period_ms: a multiple of the camera period; offset_ms: < period, in whole frames;
# priority: SCHED_FIFO 1..98 (hard tasks above every soft one); class: hard | soft.
# Optional (linux_side/pman/README.md): after: [names] (released only after these soft processes
# of the camera completed); tracker: external + program: [cmd, ...] (a CAMBADA PMAN program,
# activated under its name; needs `pman: {key: 0x9011}`, which also publishes this table as a PMAN
# table whose PMAN_msgupd changes periods / phases / deadlines on line).
processes:
  - {name: Avoid_Fr, camera: front, tracker: obstacles_front, period_ms: 50,  priority: 45, offset_ms: 0,   class: hard}
  - {name: Avoid_Om, camera: omni,  tracker: obstacles_omni,  period_ms: 50,  priority: 45, offset_ms: 0,   class: hard}
  - {name: Ball_Om,  camera: omni,  tracker: ball_omni,       period_ms: 50,  priority: 40, offset_ms: 0}
  - {name: Ball_Fr,  camera: front, tracker: ball_front,      period_ms: 50,  priority: 35, offset_ms: 0}
  - {name: KGoal,    camera: omni,  tracker: kgoal_omni,      period_ms: 100, priority: 30, offset_ms: 0}
  - {name: BGoal,    camera: front, tracker: blue_goal,       period_ms: 200, priority: 25, offset_ms: 50}
  - {name: YGoal,    camera: front, tracker: yellow_goal,     period_ms: 200, priority: 25, offset_ms: 150}
  - {name: Line,     camera: omni,  tracker: lines_omni,      period_ms: 400, priority: 20, offset_ms: 0}
  - {name: BPost,    camera: front, tracker: blue_post,       period_ms: 800, priority: 15, offset_ms: 100}
  - {name: YPost,    camera: front, tracker: yellow_post,     period_ms: 800, priority: 15, offset_ms: 200}

policy:
  soft_scheduling: normal # normal: soft trackers at SCHED_OTHER; fifo: SCHED_FIFO at their table priority (the paper)
  overload: skip          # a soft process still busy at its next activation: skip (count it) | coalesce (run once on the newest frame)
  restart_soft: true      # the supervisor restarts a soft process that dies
  restart_backoff_ms: 200
  max_restarts: 20
  rt_cpus: []             # CPUs for the RT executive; [] = any. On a robot: the isolated CPU (isolcpus=)
  soft_cpus: []
  lock_memory: true       # mlockall in the RT executive and capture processes
  strict_rt: false        # true: refuse to run without SCHED_FIFO / mlockall instead of best-effort
  watchdog_ms: 0          # hard task watchdog when no frame arrives; 0 = two camera periods

emulate:                  # workload emulation for the paper's 833 MHz Pentium III (config/experiments/paper.yaml)
  enabled: false

display:
  enabled: false          # the paper's debugging display: a window where one exists, else PNG snapshots
  snapshot_dir: build/snapshots
  snapshot_every_ms: 2000
  camera: front

status_interval_ms: 1000
trace:
  ring: 4096              # per-process trace ring (records), drained by the supervisor

# team: {name: blue, domain: 0, profile: config/dds/loopback.xml, period_ms: 100, lease_ms: 300}
#                         # optional: the supervisor also runs reflex-bridge, sharing this robot's
#                         # shared RTDB items with the team over Cyclone DDS (linux_side/team)
# gpio:                   # optional, config/gpio.yaml's format: obstacle alarm + activity pins of the hard tasks
#   chip: gpiochip0
#   obstacle_alarm: {line: 17, distance_m: 0.5, release_m: 0.55}
#   activity: {Avoid_Fr: {line: 5}, Avoid_Om: {line: 6}}
