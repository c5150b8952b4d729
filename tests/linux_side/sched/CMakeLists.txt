# Tests of linux_side/sched: response-time analysis against textbook task sets worked by hand,
# offsets, jitter, overload, and against the simulated schedule.
reflex_test(NAME sched_rta_test SOURCES rta_test.cpp LIBS reflex_sched LABELS unit TIMEOUT 60)
reflex_test(NAME sched_plan_test SOURCES plan_test.cpp LIBS reflex_sched_config LABELS unit TIMEOUT 60)
