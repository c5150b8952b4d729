# Tests of linux_side/pipeline: config validation and the dispatcher (unit).
reflex_test(NAME pipeline_config_test SOURCES config_test.cpp LIBS reflex_pipeline_core LABELS unit TIMEOUT 30)
target_compile_definitions(pipeline_config_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
reflex_test(NAME pipeline_dispatcher_test SOURCES dispatcher_test.cpp LIBS reflex_pipeline_core LABELS unit TIMEOUT 30)
target_compile_definitions(pipeline_dispatcher_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
