# linux_side/latency/: reflex-latency, the cyclictest-compatible latency harness. The library
# (reflex_latency) holds the options, the measurement, cyclictest's output format and its parser,
# so tests and the benchmark script use the very code the tool runs.
add_library(reflex_latency STATIC options.cpp cyclictest_format.cpp measure.cpp load.cpp report.cpp)
target_link_libraries(reflex_latency PUBLIC reflex_rt reflex_rt_hygiene reflex_shared reflex_rtai_static)
reflex_target(reflex_latency)

add_executable(reflex-latency main.cpp)
target_link_libraries(reflex-latency PRIVATE reflex_latency)
reflex_target(reflex-latency)
