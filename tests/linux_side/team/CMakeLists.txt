# Tests of linux_side/team: TDMA and sample validation (unit), the bridge across processes and
# network namespaces (integration).
reflex_test(NAME team_tdma_test SOURCES tdma_test.cpp LIBS reflex_team LABELS unit TIMEOUT 30)
reflex_test(NAME team_sample_check_test SOURCES sample_check_test.cpp LIBS reflex_team LABELS unit TIMEOUT 30)
