# Example executive config for reflex-executive (modules noop and spin are built in).
executive:
  shm_name: reflex.exec     # stats + trace region: read it with reflex-exec-stats --name reflex.exec
  rt_cpu: -1                # -1: the last CPU (on a robot: the isolated one)
  lock_memory: true
  strict: false             # true: refuse to run without SCHED_FIFO / mlockall / cpu_dma_latency
  trace_capacity: 1024      # records per task (power of two)
  tasks:
    - {name: Avoid_Fr, module: spin, period_ms: 50, priority: 45, params: {spin_us: 500}}
    - {name: Avoid_Om, module: spin, period_ms: 50, priority: 45, offset_ms: 0, params: {spin_us: 500}}
    - {name: Probe, module: noop, period_ms: 10, priority: 50, overrun: skip}
