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

# Cost model (paper Fig. 3): a tracker spends ns_per_pixel for every pixel it visited. A full
# 320x240 search visits ~77k pixels -> ~30 ms; a ball found next to its last position a few
# hundred pixels -> < 2.5 ms; obstacle scans (bounded) a few ms, as Avoid_* (7-9 ms upper bounds).
emulate:
  enabled: true
  ns_per_pixel: 400
  per_activation_ms: 0.5
  per_frame_grab_ms: 2
  jitter: 0.1
  seed: 2005

experiment:
  frames: 600             # 30 s of 20 fps per architecture
  output_dir: build/experiment-paper

trace:
  ring: 16384
