# Integration tests: they start reflex-vision (processes, shared memory, SCHED_FIFO where
# permitted) and check what it did through its JSON summary and its trace.
# no-asan: reflex-vision mlockall()s its RT processes; under ASan that would try to lock the
# sanitizer's shadow mappings (and ASan's slow-down turns the timing ratios into noise).
foreach(t vision_e2e vision_restart vision_overload vision_signal)
  reflex_test(NAME integration_${t}_test SOURCES ${t}_test.cpp
              LIBS reflex_pipeline reflex_report reflex_sim LABELS "integration;no-asan" TIMEOUT 120)
  target_compile_definitions(integration_${t}_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             REFLEX_VISION_BIN="$<TARGET_FILE:reflex-vision>")
  add_dependencies(integration_${t}_test reflex-vision)
endforeach()

# `team:` in the robot config: the supervisor runs reflex-bridge; reflex-monitor sees the robot.
reflex_test(NAME integration_vision_team_test SOURCES vision_team_test.cpp
            LIBS reflex_pipeline reflex_report reflex_sim LABELS "integration;no-asan" TIMEOUT 120)
target_compile_definitions(integration_vision_team_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           REFLEX_VISION_BIN="$<TARGET_FILE:reflex-vision>" REFLEX_MONITOR_BIN="$<TARGET_FILE:reflex-monitor>")
add_dependencies(integration_vision_team_test reflex-vision reflex-bridge reflex-monitor)


# PMAN in reflex-vision: precedence, the published PMAN table, an external PMAN program, an on-line change.
reflex_test(NAME integration_vision_pman_test SOURCES vision_pman_test.cpp
            LIBS reflex_pipeline reflex_report reflex_sim LABELS "integration;no-asan" TIMEOUT 120)
target_compile_definitions(integration_vision_pman_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           REFLEX_VISION_BIN="$<TARGET_FILE:reflex-vision>" REFLEX_PMAN_BIN="$<TARGET_FILE:reflex-pman>"
                           REFLEX_PMAN_SLAVE="$<TARGET_FILE:pman_test_slave>")
add_dependencies(integration_vision_pman_test reflex-vision reflex-pman pman_test_slave)
