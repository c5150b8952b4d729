# tests/linux_side/latency/: reflex-latency options, output format (against real cyclictest) and JSON.
reflex_test(NAME latency_test SOURCES latency_test.cpp LIBS reflex_latency LABELS integration TIMEOUT 120)
target_compile_definitions(latency_test PRIVATE REFLEX_LATENCY_BIN="$<TARGET_FILE:reflex-latency>")
add_dependencies(latency_test reflex-latency)
