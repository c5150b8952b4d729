# Tests of linux_side/pipeline: config validation (unit).
reflex_test(NAME pipeline_config_test SOURCES config_test.cpp LIBS reflex_pipeline_core LABELS unit TIMEOUT 30)
target_compile_definitions(pipeline_config_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The issue-7 hardware wired into the pipeline (GPIO in the hard tasks, camera controls, capture
# pacing, camera health) through the fakes; and reflex-vision's start-up refusal without hardware.
reflex_test(NAME pipeline_hw_wiring_test SOURCES hw_wiring_test.cpp
            LIBS reflex_pipeline reflex_tasks reflex_hw_fake reflex_capture_v4l2_fake LABELS unit TIMEOUT 30)
reflex_test(NAME pipeline_vision_startup_test SOURCES vision_startup_test.cpp
            LIBS reflex_pipeline reflex_report LABELS "integration;no-asan" TIMEOUT 60)
target_compile_definitions(pipeline_vision_startup_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           REFLEX_VISION_BIN="$<TARGET_FILE:reflex-vision>")
add_dependencies(pipeline_vision_startup_test reflex-vision)
