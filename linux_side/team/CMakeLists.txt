# linux_side/team: the RTDB shared across robots over Cyclone DDS (reflex-bridge), adaptive TDMA,
# and reflex-monitor. Targets: reflex_team_idl (idlc-generated C types), reflex_team (library),
# reflex-bridge, reflex-monitor.
find_package(CycloneDDS REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)

idlc_generate(TARGET reflex_team_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/reflex_team.idl WARNINGS no-implicit-extensibility)

add_library(reflex_team STATIC
  tdma.cpp
  sample_check.cpp
  team_config.cpp
  team_dds.cpp
  bridge.cpp)
target_include_directories(reflex_team PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(reflex_team PUBLIC reflex_shared reflex_team_idl CycloneDDS::ddsc nlohmann_json::nlohmann_json
                                   PRIVATE reflex_pipeline_core)
target_compile_definitions(reflex_team PRIVATE REFLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
reflex_target(reflex_team)

# The RTDB side of the bridge (kept out of reflex_team so TDMA/validation tests need no RTDB).
add_library(reflex_team_rtdb STATIC team_view.cpp)
target_link_libraries(reflex_team_rtdb PUBLIC reflex_team reflex_rtdb)
reflex_target(reflex_team_rtdb)

add_executable(reflex-bridge bridge_main.cpp)
target_link_libraries(reflex-bridge PRIVATE reflex_team_rtdb CLI11::CLI11)
reflex_target(reflex-bridge)
add_executable(reflex-monitor monitor_main.cpp)
target_link_libraries(reflex-monitor PRIVATE reflex_team_rtdb reflex_pipeline_core CLI11::CLI11)
reflex_target(reflex-monitor)
install(TARGETS reflex-bridge reflex-monitor RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/dds DESTINATION ${CMAKE_INSTALL_DATADIR}/reflex)
