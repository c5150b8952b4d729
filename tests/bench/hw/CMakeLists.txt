# Hardware-path benchmarks: the obstacle alarm / activity pin calls the hard tasks make (over the
# fake backend: reflex's own cost, without the ioctl), and V4L2 next() over the fake driver
# (320x240 YUYV: poll + DQBUF + copy + QBUF bookkeeping).
add_executable(bench_hw bench_hw.cpp)
target_link_libraries(bench_hw PRIVATE reflex_hw_fake reflex_capture_v4l2_fake benchmark::benchmark Threads::Threads)
reflex_target(bench_hw)
