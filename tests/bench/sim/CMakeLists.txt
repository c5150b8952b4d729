# Synthetic field benchmark: rendering front and omni at 320x240 and 640x480 (target: well under
# 5 ms per frame per camera at 320x240 on one core) and one world step.
add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE reflex_sim benchmark::benchmark Threads::Threads)
target_compile_definitions(bench_sim PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
reflex_target(bench_sim)
