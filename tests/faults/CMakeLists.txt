# Fault injection (label "faults"): reflex-vision given bad configs, missing and corrupt files,
# crafted shared memory, killed / stopped / crashing processes and signals — each test injects
# one fault and checks what reflex does: a clear error before anything starts, or the fault
# said, counted and in the exit code while the hard tasks run on. The README's fault table
# names the test of each row. no-asan: reflex-vision mlockall()s its RT processes.
foreach(t faults_config faults_runtime faults_shm)
  reflex_test(NAME ${t}_test SOURCES ${t}_test.cpp
              LIBS reflex_pipeline reflex_executive reflex_report reflex_sim LABELS "faults;integration;no-asan" TIMEOUT 180)
  target_compile_definitions(${t}_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             REFLEX_VISION_BIN="$<TARGET_FILE:reflex-vision>")
  add_dependencies(${t}_test reflex-vision)
endforeach()
