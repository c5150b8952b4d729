# Tests of linux_side/team: TDMA and sample validation (unit), the bridge across processes and
# network namespaces (integration).
find_package(nlohmann_json REQUIRED)
find_package(CycloneDDS REQUIRED)
reflex_test(NAME team_tdma_test SOURCES tdma_test.cpp LIBS reflex_team LABELS unit TIMEOUT 30)
reflex_test(NAME team_sample_check_test SOURCES sample_check_test.cpp LIBS reflex_team LABELS unit TIMEOUT 30)
reflex_test(NAME team_bridge_concurrency_test SOURCES bridge_concurrency_test.cpp LIBS reflex_team LABELS unit concurrency TIMEOUT 60)
target_compile_definitions(team_bridge_concurrency_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
reflex_test(NAME team_view_test SOURCES team_view_test.cpp LIBS reflex_team_rtdb LABELS unit TIMEOUT 30)
target_compile_definitions(team_view_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
reflex_test(NAME team_config_test SOURCES team_config_test.cpp LIBS reflex_team LABELS unit TIMEOUT 30)
target_compile_definitions(team_config_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
reflex_test(NAME team_loopback_test SOURCES team_loopback_test.cpp LIBS reflex_team_rtdb LABELS integration TIMEOUT 90)
target_compile_definitions(team_loopback_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(team_loopback_test reflex-bridge reflex-monitor)
reflex_test(NAME team_inject_test SOURCES team_inject_test.cpp LIBS reflex_team_rtdb LABELS integration TIMEOUT 90)
target_compile_definitions(team_inject_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(team_inject_test reflex-bridge reflex-monitor)
find_package(CLI11 REQUIRED)
add_executable(tap-relay tap_relay.cpp)
target_link_libraries(tap-relay PRIVATE CLI11::CLI11)
reflex_target(tap-relay)
reflex_test(NAME team_netns_test SOURCES team_netns_test.cpp LIBS reflex_team_rtdb LABELS integration TIMEOUT 180)
target_compile_definitions(team_netns_test PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(team_netns_test reflex-bridge tap-relay)

# The browser test of reflex-monitor --web and the MCAP round trip: node tests (node's own runner)
# with npm packages from tests/linux_side/team/js (installed by ./run.sh test), Chromium from
# Debian. team-world-probe writes the robots' world-state inputs into their RTDBs.
add_executable(team-world-probe world_probe.cpp)
target_link_libraries(team-world-probe PRIVATE reflex_rtdb CLI11::CLI11)
reflex_target(team-world-probe)
find_program(REFLEX_NODE node)
if(REFLEX_NODE)
  foreach(t web_view mcap_record)
    add_test(NAME team_${t}_test COMMAND ${REFLEX_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/js/${t}.test.mjs)
    set_tests_properties(team_${t}_test PROPERTIES TIMEOUT 150 LABELS integration
      ENVIRONMENT "REFLEX_BIN=$<TARGET_FILE_DIR:reflex-monitor>;REFLEX_SOURCE=${PROJECT_SOURCE_DIR};REFLEX_ARTIFACTS=${CMAKE_BINARY_DIR}/artifacts/team")
  endforeach()
endif()

# Portability of the IDL: eProsima's fastddsgen output must compile and work (skips without it).
add_test(NAME team_idl_fastddsgen_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fastddsgen_test.sh ${PROJECT_SOURCE_DIR}/linux_side/team/idl/reflex_team.idl
                 ${CMAKE_CURRENT_SOURCE_DIR}/fastddsgen_check.cpp ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen)
set_tests_properties(team_idl_fastddsgen_test PROPERTIES TIMEOUT 240 LABELS unit SKIP_RETURN_CODE 77)
