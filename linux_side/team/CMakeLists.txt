# linux_side/team: the RTDB shared across robots over Cyclone DDS (reflex-bridge), adaptive TDMA,
# and reflex-monitor. Targets: reflex_team_idl (idlc-generated C types), reflex_team (library),
# reflex-bridge, reflex-monitor.
find_package(CycloneDDS REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)

idlc_generate(TARGET reflex_team_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/reflex_team.idl WARNINGS no-implicit-extensibility)

add_library(reflex_team STATIC
  tdma.cpp
  sample_check.cpp)
target_include_directories(reflex_team PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(reflex_team PUBLIC reflex_shared reflex_team_idl CycloneDDS::ddsc)
reflex_target(reflex_team)
