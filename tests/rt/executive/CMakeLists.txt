# tests/rt/executive/: the executive. executive_test starts threads and a reader process
# (concurrency: also under TSan). noalloc_test replaces malloc/operator new to count RT-thread
# heap calls; it is left out of ASan (no-asan), which must own malloc itself.
reflex_test(NAME rt_executive_test SOURCES executive_test.cpp LIBS reflex_executive cap
            LABELS concurrency TIMEOUT 120)
target_compile_definitions(rt_executive_test PRIVATE REFLEX_EXEC_STATS_BIN="$<TARGET_FILE:reflex-exec-stats>")
add_dependencies(rt_executive_test reflex-exec-stats)
if(NOT REFLEX_SANITIZE)
  reflex_test(NAME rt_executive_noalloc_test SOURCES noalloc_test.cpp LIBS reflex_executive LABELS unit no-asan TIMEOUT 120)
endif()
