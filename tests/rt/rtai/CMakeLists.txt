# Tests of the RTAI API (rt/rtai). Each binary uses its own registry namespace (rtai_test_env.hpp).
set(RTAI_TEST_LIBS reflex_rtai_static)
reflex_test(NAME rtai_names_time_test SOURCES names_time_test.cpp LIBS ${RTAI_TEST_LIBS} LABELS "unit" TIMEOUT 60)
reflex_test(NAME rtai_periodic_test SOURCES periodic_test.cpp LIBS ${RTAI_TEST_LIBS} LABELS "unit" TIMEOUT 60)
reflex_test(NAME rtai_codes_test SOURCES codes_test.cpp LIBS ${RTAI_TEST_LIBS} LABELS "unit" TIMEOUT 120)
reflex_test(NAME rtai_stack_test SOURCES stack_test.cpp LIBS ${RTAI_TEST_LIBS} LABELS "unit" TIMEOUT 60)
reflex_test(NAME rtai_sem_mbx_msg_test SOURCES sem_mbx_msg_test.cpp LIBS ${RTAI_TEST_LIBS} LABELS "concurrency" TIMEOUT 60)
reflex_test(NAME rtai_api_test SOURCES api_test.cpp LIBS ${RTAI_TEST_LIBS} LABELS "concurrency" TIMEOUT 120)
reflex_test(NAME rtai_signal_test SOURCES signal_test.cpp LIBS ${RTAI_TEST_LIBS} LABELS "concurrency" TIMEOUT 120)
reflex_test(NAME rtai_process_test SOURCES process_test.cpp LIBS ${RTAI_TEST_LIBS} LABELS "concurrency" TIMEOUT 60)
reflex_test(NAME rtai_lifecycle_test SOURCES lifecycle_test.cpp LIBS ${RTAI_TEST_LIBS} LABELS "concurrency" TIMEOUT 120)
reflex_test(NAME rtai_priority_test SOURCES priority_test.cpp LIBS ${RTAI_TEST_LIBS} LABELS "concurrency" TIMEOUT 60)
# Pins two SCHED_FIFO tasks to one CPU and checks their order: another test running beside it
# (ctest -j) on that CPU delays the low task and scrambles the trace, so it runs alone.
set_tests_properties(rtai_priority_test PROPERTIES RUN_SERIAL TRUE)

# The RTAI-style example, built as C against the shared library, and the test that runs it.
add_executable(rtai_example rtai_example.c)
target_link_libraries(rtai_example PRIVATE reflex_rtai)
reflex_target(rtai_example)
reflex_test(NAME rtai_example_test SOURCES example_test.cpp LIBS ${RTAI_TEST_LIBS} LABELS "integration" TIMEOUT 60)
target_compile_definitions(rtai_example_test PRIVATE REFLEX_RTAI_EXAMPLE="$<TARGET_FILE:rtai_example>")
add_dependencies(rtai_example_test rtai_example)

# No allocation on the hot calls (malloc hooked in the test binary). no-asan: ASan owns malloc.
reflex_test(NAME rtai_noalloc_test SOURCES noalloc_test.cpp LIBS ${RTAI_TEST_LIBS} LABELS "unit;no-asan" TIMEOUT 60)

# Install into a temporary prefix, then build RTAI-style programs with gcc and clang and nothing but
# pkg-config reflex-rtai, and run them. It installs the whole build tree, so it depends on every
# installed target (built by `all`). no-asan: the programs are plain C builds (see the install test).
reflex_test(NAME rtai_installed_programs_test SOURCES installed_programs_test.cpp LABELS "integration;no-asan" TIMEOUT 600)
target_include_directories(rtai_installed_programs_test PRIVATE ${PROJECT_SOURCE_DIR})  # tests/linux_side/rtdb/installed/installed_prefix.hpp
target_compile_definitions(rtai_installed_programs_test PRIVATE
  REFLEX_BUILD_DIR="${CMAKE_BINARY_DIR}"
  REFLEX_RTAI_PROGRAMS="${CMAKE_CURRENT_SOURCE_DIR}/programs"
  REFLEX_RTAI_BENCH="${PROJECT_SOURCE_DIR}/tests/bench/rtai"
  REFLEX_RTAI_EXAMPLE_SRC="${CMAKE_CURRENT_SOURCE_DIR}/rtai_example.c")
