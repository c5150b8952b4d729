# RTAI API benchmark: cost of rt_get_time, uncontended SEM, MBX, and thread-to-thread wake-ups
# (SEM ping-pong and rt_rpc) against std::binary_semaphore as the reference.
add_executable(bench_rtai bench_rtai.cpp)
target_link_libraries(bench_rtai PRIVATE reflex_rtai_static benchmark::benchmark Threads::Threads)
reflex_target(bench_rtai)

# A latency/display pair written like RTAI's testsuite programs (C, against the shared library);
# tests/bench/latency/run.sh compares its median with reflex-latency and cyclictest.
foreach(prog rtai_latency rtai_display)
  add_executable(${prog} ${prog}.c)
  target_link_libraries(${prog} PRIVATE reflex_rtai)
  reflex_target(${prog})
endforeach()
