# Tests of linux_side/team: TDMA and sample validation (unit), the bridge across processes and
# network namespaces (integration).
reflex_test(NAME team_tdma_test SOURCES tdma_test.cpp LIBS reflex_team LABELS unit TIMEOUT 30)
reflex_test(NAME team_sample_check_test SOURCES sample_check_test.cpp LIBS reflex_team LABELS unit TIMEOUT 30)
reflex_test(NAME team_loopback_test SOURCES team_loopback_test.cpp LIBS reflex_team_rtdb LABELS integration TIMEOUT 90)
target_compile_definitions(team_loopback_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(team_loopback_test reflex-bridge reflex-monitor)
reflex_test(NAME team_inject_test SOURCES team_inject_test.cpp LIBS reflex_team_rtdb LABELS integration TIMEOUT 90)
target_compile_definitions(team_inject_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(team_inject_test reflex-bridge reflex-monitor)
reflex_test(NAME team_netns_test SOURCES team_netns_test.cpp LIBS reflex_team_rtdb LABELS integration TIMEOUT 120)
target_compile_definitions(team_netns_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(team_netns_test reflex-bridge)
