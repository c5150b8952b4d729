# tests/rt/sched/: RT hygiene and periodic timer semantics (forks an unprivileged child).
reflex_test(NAME rt_sched_test SOURCES sched_test.cpp LIBS reflex_rt_hygiene cap LABELS unit TIMEOUT 60)
