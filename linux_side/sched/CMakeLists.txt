# linux_side/sched/: schedulability analysis (fixed-priority response-time analysis) — the
# admission check at start-up and the reports. Ordinary non-RT code. Target: reflex_sched.
add_library(reflex_sched STATIC rta.cpp)
target_link_libraries(reflex_sched PUBLIC reflex_shared)
reflex_target(reflex_sched)
