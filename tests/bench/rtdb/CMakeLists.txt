# RTDB benchmark: DB_put/DB_get of a 64-byte and a 4 KiB item (target: 64-byte DB_get < 100 ns).
add_executable(bench_rtdb bench_rtdb.cpp)
target_link_libraries(bench_rtdb PRIVATE reflex_rtdb benchmark::benchmark Threads::Threads)
reflex_target(bench_rtdb)
