# The paper's experiment (Pedreiras et al. 2005, section 5): the default robot config with the
# workload of the 833 MHz Pentium III emulated, SCHED_FIFO trackers at their Table 2 priorities,
# and the whole subsystem on ONE CPU as on the paper's machine. reflex-vision --experiment paper
# runs monolithic then modular on the same seeded synthetic input for `frames` frames each.
base: ../robot.yaml

instance: reflex-paper

policy:
  soft_scheduling: fifo   # the paper: FIFO scheduler, priorities 15-50
  overload: skip
  rt_cpus: [1]            # one CPU for everything, like the paper's single Pentium III
  soft_cpus: [1]

# Cost model (paper Fig. 3): a tracker spends ns_per_pixel of CPU time for every pixel it
# visited. The ball search reads every other pixel of every other row: a full 320x240 search
# (ball lost) visits 19200 pixels -> ~10 ms, a ball found near its last position a few hundred
# -> < 2.5 ms; the bounded obstacle scans (8435 / 5912 pixels) -> 4.2 / 3.0 ms (the paper's
# Avoid_* upper bounds were 9 / 7 ms).
emulate:
  enabled: true
  ns_per_pixel: 500
  per_activation_ms: 0.5
  per_frame_grab_ms: 2
  jitter: 0.1
  seed: 2005

experiment:
  frames: 400             # 20 s of 20 fps per architecture
  output_dir: build/experiment-paper

trace:
  ring: 16384
