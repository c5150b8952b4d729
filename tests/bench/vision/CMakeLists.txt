# Vision benchmarks: classification of a frame, the robot's ball detector frame by frame (ball
# absent, near, far, and its worst cases) and the same job done with OpenCV (cvtColor, inRange,
# connectedComponentsWithStats) on the same frames.
add_executable(bench_vision bench_vision.cpp)
target_link_libraries(bench_vision PRIVATE reflex_vision benchmark::benchmark)
target_compile_definitions(bench_vision PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
reflex_target(bench_vision)
