# Benchmarks of shared/: SPSC ring vs boost::lockfree::spsc_queue (throughput, round trip) and the
# latest-value cell under a concurrent writer/reader, threads pinned to CPUs 0 and 1.
find_package(Boost REQUIRED)
foreach(b ring cell)
  add_executable(bench_shared_${b} bench_shared_${b}.cpp)
  target_link_libraries(bench_shared_${b} PRIVATE reflex_shared benchmark::benchmark Threads::Threads)
  reflex_target(bench_shared_${b})
endforeach()
target_link_libraries(bench_shared_ring PRIVATE Boost::headers)
