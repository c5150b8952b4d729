# Tests of rt/tasks: the camera module's hard path makes no heap call after init (malloc/new
# hooked in this binary; no-asan: ASan must own malloc itself). It hosts the RT executive role
# in-process.
if(NOT REFLEX_SANITIZE)
  reflex_test(NAME camera_task_noalloc_test SOURCES camera_task_noalloc_test.cpp
              LIBS reflex_pipeline reflex_tasks_camera LABELS "unit;no-asan" TIMEOUT 120)
  target_compile_definitions(camera_task_noalloc_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
