# Team benchmark: run.sh drives reflex-bridge processes with team-bench-probe and compares with
# Cyclone's ddsperf (see run.sh).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
add_executable(team-bench-probe team_bench_probe.cpp)
target_link_libraries(team-bench-probe PRIVATE reflex_rtdb reflex_team CLI11::CLI11 nlohmann_json::nlohmann_json)
reflex_target(team-bench-probe)
add_dependencies(team-bench-probe reflex-bridge reflex-monitor)
