# Tests of linux_side/report: statistics against a hand-made trace, file format, export, plots;
# the schedulability report against a hand-made trace, and on a real reflex-vision run.
reflex_test(NAME report_test SOURCES report_test.cpp LIBS reflex_report LABELS unit TIMEOUT 60)
reflex_test(NAME report_schedulability_test SOURCES schedulability_test.cpp LIBS reflex_report_sched LABELS unit TIMEOUT 60)
reflex_test(NAME report_schedulability_vision_test SOURCES schedulability_vision_test.cpp
            LIBS reflex_report_sched LABELS "integration;no-asan" TIMEOUT 120)
target_compile_definitions(report_schedulability_vision_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           REFLEX_VISION_BIN="$<TARGET_FILE:reflex-vision>" REFLEX_REPORT_BIN="$<TARGET_FILE:reflex-report>")
add_dependencies(report_schedulability_vision_test reflex-vision reflex-report)
