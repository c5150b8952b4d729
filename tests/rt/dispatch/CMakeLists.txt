# Tests of rt/dispatch: the release rule on the paper's table, the overload policies, the
# release/complete protocol with a process (unit; the protocol across threads also under TSan).
reflex_test(NAME dispatch_test SOURCES dispatcher_test.cpp LIBS reflex_pipeline_core LABELS "unit;concurrency" TIMEOUT 30)
target_compile_definitions(dispatch_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
reflex_test(NAME dispatch_pman_test SOURCES dispatcher_pman_test.cpp LIBS reflex_dispatch LABELS unit TIMEOUT 30)
target_include_directories(dispatch_pman_test PRIVATE ${PROJECT_SOURCE_DIR})
