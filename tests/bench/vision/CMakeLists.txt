# Vision benchmarks: classification of a frame, the ball search worst case (ball absent: full
# scan) and the same job done with OpenCV (cvtColor, inRange, connectedComponentsWithStats).
add_executable(bench_vision bench_vision.cpp)
target_link_libraries(bench_vision PRIVATE reflex_vision benchmark::benchmark)
reflex_target(bench_vision)
